"""One closed loop: a controller driving a simulated plant (the paper's Section 5 testbed).

- :mod:`modelgen.sim.world`: the parameters of the simulated world (servos, mismatch, object,
  support, sensors, pushes, effects of real hardware).
- :mod:`modelgen.sim.scenarios`: the four objects of Table 1, presets, one :class:`Scenario`.
- :mod:`modelgen.sim.trajectories`: the circle of Eq. 62, our rectangle (Eq. 63 is lost) and
  a user's path file with its C2 spline.
- :mod:`modelgen.sim.plants`: the plants: ``analytic`` (ours, Python, the reference),
  ``mujoco``, ``compiled`` (the analytic plant and the driver in C around ``nnvsic_step``),
  ``effects`` (delay, elastic joints, sensor filter) and ``render``.
- :mod:`modelgen.sim.trace`: the trace's columns and table.
- :mod:`modelgen.sim.loop`: the controller factory, the engine choice and the loop itself.

Many cases and their verdicts (metrics, campaign, sweep, figures) are
:mod:`modelgen.experiments`. The model and every choice are described in
``docs/simulation.md``.
"""
