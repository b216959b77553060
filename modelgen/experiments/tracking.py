"""The tracking criterion of the sweep and the campaign: one function, `tracked`.

A case is **tracked** when all of these hold (:func:`tracked`):

- the object was not dropped (``metrics["dropped"]`` of
  :func:`modelgen.experiments.case.case_metrics`);
- the controller never faulted (no sample with a negative status);
- over the **hold window** the *true* squeeze f_true(t) (the plant's mean normal contact
  force, free of sensor noise and bias) stays within f_d (1 +- band), band = 10 %, at every
  control sample.

The hold window runs from ``HOLD_START_S`` = 40 s to the end of the run: 30 s after the
trajectory starts at 10 s, past the slowest settling time of the paper's Table 4 (39 s), so a
controller has had the time the paper's slowest one needed; it keeps the pushes of the sweep's
object (45 s and 60 s) and the rest of the path. A run shorter than 80 s holds over its second
half instead. The criterion reads the true squeeze, not the measured f_I, so that sensor noise
(sigma ~ 0.14 N on f_I) does not decide it for a small f_d.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from modelgen.sim.scenarios import Scenario
    from modelgen.sim.trace import Trace

__all__ = ["FAILURES", "HOLD_START_S", "Verdict", "hold_start", "tracked"]

HOLD_START_S = 40.0
"""Start of the hold window (s) in a run of at least twice this length."""

FAILURES = ("", "dropped", "fault", "out of band")
"""Values of :attr:`Verdict.failure`, in the order they are checked ("": tracked)."""


@dataclass(frozen=True)
class Verdict:
    """Whether a case tracked f_d, and why not.

    Attributes
    ----------
    tracked : bool
        The criterion of the module docstring.
    failure : str
        ``""`` when tracked, else the first failed check: ``dropped``, ``fault`` or
        ``out of band``.
    hold_start_s : float
        Start of the hold window (s).
    hold_error_max_N : float
        Largest |f_true - f_d| over the hold window (N).
    hold_error_max_pct : float
        The same, in % of f_d.
    hold_out_s : float or None
        First sample of the hold window outside the band (s), None if there is none.
    """

    tracked: bool
    failure: str
    hold_start_s: float
    hold_error_max_N: float
    hold_error_max_pct: float
    hold_out_s: float | None

    def as_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (JSON-ready)."""
        return dict(asdict(self))


def hold_start(duration: float) -> float:
    """Start of the hold window (s) of a run of ``duration`` seconds."""
    return HOLD_START_S if duration >= 2.0 * HOLD_START_S else 0.5 * duration


def tracked(trace: Trace, scenario: Scenario, metrics: dict[str, Any]) -> Verdict:
    """The tracking verdict of one case.

    Parameters
    ----------
    trace
        The run (:class:`modelgen.sim.trace.Trace`): reads ``t``, ``f_true`` and ``status``.
    scenario
        Its scenario: ``f_d`` (N), ``band`` (fraction of f_d) and ``duration`` (s).
    metrics
        Its :func:`modelgen.experiments.case.case_metrics`: reads ``dropped``.

    Returns
    -------
    Verdict
    """
    t = trace["t"]
    f_d = float(scenario.f_d)
    t_hold = hold_start(float(scenario.duration))
    sel = t >= t_hold - 1e-9
    err = np.abs(trace["f_true"][sel] - f_d)
    bound = float(scenario.band) * abs(f_d)
    worst = float(err.max()) if err.size else 0.0
    out = np.flatnonzero(err > bound)
    out_s = float(t[sel][out[0]]) if out.size else None
    if bool(metrics["dropped"]):
        failure = "dropped"
    elif bool(np.any(trace["status"] < 0)):
        failure = "fault"
    elif out_s is not None or not err.size:
        failure = "out of band"
    else:
        failure = ""
    return Verdict(tracked=failure == "", failure=failure, hold_start_s=t_hold,
                   hold_error_max_N=worst,
                   hold_error_max_pct=100.0 * worst / f_d if f_d else 0.0,
                   hold_out_s=out_s)
