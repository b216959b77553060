"""Many cases and their verdicts: the paper's Tables 3-4, the sweep, ablations, figures.

- :mod:`modelgen.experiments.case`: one case run, measured and written.
- :mod:`modelgen.experiments.metrics`: settling time, steady-state error, overshoot, IAE, RMSE,
  control metrics and push responses.
- :mod:`modelgen.experiments.tracking`: the verdict of one case (tracked, dropped, ...).
- :mod:`modelgen.experiments.ablations`: the NNVSIC ablations (WNN frozen, printed law).
- :mod:`modelgen.experiments.law_readings`: the readings of Eq. 27-28 side by side.
- :mod:`modelgen.experiments.paper_tables`: the paper's published Tables 3 and 4.
- :mod:`modelgen.experiments.execute`, :mod:`modelgen.experiments.store`: running many cases
  (local processes or a Dask scheduler) and storing them resumably.
- :mod:`modelgen.experiments.campaign`, :mod:`modelgen.experiments.sweep`: the campaign and
  the stiffness x width sweep.
- :mod:`modelgen.experiments.plant_compare`: two campaigns' tables side by side.
- :mod:`modelgen.experiments.plots`: the figures (matplotlib, Agg backend, PNG).
"""
