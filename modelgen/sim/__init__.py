"""Closed-loop simulator and experiment campaign: the paper's Section 5 replayed.

- :mod:`modelgen.sim.plant`: two arms with a servo lag following joint commands (their own
  Pinocchio kinematics, with injectable model mismatch), a compliant object held by friction
  grips, a support that releases, gravity, pushes, F/T sensors with noise and bias.
- :mod:`modelgen.sim.trajectories`: the circle of Eq. 62 and our rectangle (Eq. 63 is lost).
- :mod:`modelgen.sim.scenarios`: the four objects of Table 1 and every scenario parameter.
- :mod:`modelgen.sim.metrics`: settling time, steady-state error, overshoot, IAE, RMSE.
- :mod:`modelgen.sim.run`: one closed-loop case (controller + plant), its trace and files.
- :mod:`modelgen.sim.campaign`: 4 methods x 4 objects x 2 trajectories, Tables 3-4.
- :mod:`modelgen.sim.plots`: the figures (matplotlib, Agg backend, PNG).
- :mod:`modelgen.sim.paper_tables`: the paper's published Tables 3 and 4.

The model and every choice are described in ``docs/simulation.md``.
"""
