"""Force-tracking metrics of the paper's Tables 3-4 (Eq. 64-65), each defined once here.

All act on the tracked internal force f_I(t) (the controller's diagnostic ``f_I``, N, as the
controller measures it: from the sensors, noise included) sampled at the control instants
t_k, against the desired f_d (N). Let df(t) = f_d - f_I(t). The run's windows:

- the **metric window** W = [t0, t_end]: from t0 = 0, the start of the run, when the
  controller starts to squeeze from out of contact (the paper's "not initially in touch"),
  to the last sample;
- the **settling window** S = [t0, t_dist): W cut at the onset t_dist of the first external
  push (the end of the run when there is none), so that a push is not read as a slow
  response;
- the **steady window** = the last ``steady_window`` seconds of the run (20 s by default;
  the second half of the run when the run is shorter than twice that).

Definitions (:func:`force_metrics`):

- **settling time** (s): the smallest t_s in S such that |df(t)| <= band f_d for every sample
  of [t_s, t_dist), minus t0; band = 10 %. It needs at least ``min_hold`` (1 s) of samples in
  the band before t_dist; else the run did not settle (``None``).
- **steady-state error** (N): the mean of |df| over the steady window.
- **overshoot** (%): 100 (max f_I - f_d) / f_d over the samples of S from the first one with
  f_I >= f_d on; 0 when f_I never reaches f_d in S.
- **IAE** (N s), Eq. 64: the integral of |df| over W (trapezoidal rule on the samples).
- **RMSE** (N), Eq. 65: sqrt(mean of df^2) over the samples of W.

Extra values: the peak |df| in the steady window, the peak f_I over W, whether f_I reached f_d.

**Control metrics** (:func:`control_metrics`) read the plant's *true* squeeze f_true(t) (the
mean normal contact force, free of sensor noise and bias) beside the measured f_I(t), so that
what the controller did is told apart from what the sensor adds:

- **noise floor** (N): the mean of |f_I - f_true| over the steady window, the steady-state
  error that a perfect controller (f_true = f_d) would show on the measured force;
  ``noise_sd_N`` is the standard deviation of f_I - f_true there;
- **steady-state error, true** (N): the mean of |f_d - f_true| over the steady window
  (``steady_state_error_N`` above is the same on the measured f_I);
- **push response**, for each push k of the scenario that starts inside the run, over its
  window [t0_k, t0_(k+1)) (to the end of the run for the last): the **peak deviation** (N),
  max |f_true - f_d| in the window, and the **recovery time** (s), from t0_k to the first
  sample after which f_true stays in the band f_d (1 +- band) up to the end of the window
  (0 when it never left the band; None when the window ends outside the band);
- **approach / hold split**: the band entry t_in is the first sample with
  |f_true - f_d| <= band f_d; the approach is [0, t_in), the hold [t_in, end]; IAE and RMSE
  of f_d - f_true on each (IAE by the trapezoidal rule, RMSE over the samples; a part with
  fewer than two samples has IAE 0, and the hold of a run that never enters the band is
  empty: None).

**Stability margin** (:func:`stability_margin`) reads the controller's margin of the paper's
Lyapunov condition, min(α₁, α₂) of Section 4 (1/s, the diagnostics ``lyap1``/``lyap2``, the
smaller of the two in the trace column ``lyap``; docs/paper.md, "The stability condition"),
over the cycles in which the law's state advances (the lifecycle's approach, squeeze, hold
and release): its minimum (``lyap_margin_min``), the share of those cycles where it is not
positive, i.e. where the condition that the proof needs is violated (``lyap_violated_share``,
0-1), and the first such cycle (``lyap_first_violation_s``, None if none). Only NNVSIC has
the condition; for the other methods every value is None.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import numpy.typing as npt

__all__ = [
    "BAND",
    "ControlMetrics",
    "PushResponse",
    "control_metrics",
    "push_response",
    "STEADY_WINDOW",
    "ForceMetrics",
    "NO_MARGIN",
    "StabilityMargin",
    "force_metrics",
    "iae",
    "overshoot_pct",
    "rmse",
    "settling_time",
    "stability_margin",
    "steady_state_error",
]

BAND = 0.10
"""Settling band, as a fraction of f_d."""

STEADY_WINDOW = 20.0
"""Length of the steady window at the end of a run (s)."""

MIN_HOLD = 1.0
"""Shortest stay in the band, before the settling window ends, that counts as settled (s)."""


def _arrays(t: npt.ArrayLike, f: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    ta = np.asarray(t, dtype=float).reshape(-1)
    fa = np.asarray(f, dtype=float).reshape(-1)
    if ta.shape != fa.shape or ta.size == 0:
        raise ValueError("t and f_I must be non-empty and of the same length")
    return ta, fa


def settling_time(t: npt.ArrayLike, f_i: npt.ArrayLike, f_d: float, *, t0: float = 0.0,
                  t_end: float | None = None, band: float = BAND,
                  min_hold: float = MIN_HOLD) -> float | None:
    """Settling time (s) of f_I into ``f_d (1 +- band)``, over the window [t0, t_end).

    Returns
    -------
    float or None
        t_s - t0, with t_s the first sample after which every sample of the window is in the
        band; None when the last in-band stretch is shorter than ``min_hold`` (not settled).
    """
    ta, fa = _arrays(t, f_i)
    end = ta[-1] + 1e-12 if t_end is None else t_end
    sel = (ta >= t0) & (ta < end)
    ts, fs = ta[sel], fa[sel]
    if ts.size == 0:
        return None
    inside = np.abs(fs - f_d) <= band * abs(f_d)
    if not inside[-1]:
        return None
    out = np.flatnonzero(~inside)
    k = 0 if out.size == 0 else int(out[-1]) + 1
    if ts[-1] - ts[k] < min_hold - 1e-9:
        return None
    return float(ts[k] - t0)


def overshoot_pct(t: npt.ArrayLike, f_i: npt.ArrayLike, f_d: float, *, t0: float = 0.0,
                  t_end: float | None = None) -> tuple[float, bool]:
    """Overshoot (%) over [t0, t_end): 100 (max f_I - f_d) / f_d after f_I first reaches f_d.

    Returns
    -------
    (float, bool)
        The overshoot (0 if f_I never reaches f_d) and whether it reached f_d.
    """
    ta, fa = _arrays(t, f_i)
    end = ta[-1] + 1e-12 if t_end is None else t_end
    fs = fa[(ta >= t0) & (ta < end)]
    hit = np.flatnonzero(fs >= f_d)
    if hit.size == 0 or f_d == 0.0:
        return 0.0, bool(hit.size)
    return float(100.0 * (fs[hit[0]:].max() - f_d) / f_d), True


def steady_state_error(t: npt.ArrayLike, f_i: npt.ArrayLike, f_d: float, *,
                       window: float = STEADY_WINDOW) -> tuple[float, float]:
    """Mean and peak |f_d - f_I| (N) over the last ``window`` seconds (half the run if short)."""
    ta, fa = _arrays(t, f_i)
    span = ta[-1] - ta[0]
    w = window if span >= 2.0 * window else 0.5 * span
    err = np.abs(f_d - fa[ta >= ta[-1] - w])
    return float(err.mean()), float(err.max())


def iae(t: npt.ArrayLike, f_i: npt.ArrayLike, f_d: float, *, t0: float = 0.0) -> float:
    """IAE (N s), Eq. 64: the integral of |f_d - f_I| dt over [t0, end], trapezoidal rule."""
    ta, fa = _arrays(t, f_i)
    sel = ta >= t0
    if np.count_nonzero(sel) < 2:
        return 0.0
    return float(np.trapezoid(np.abs(f_d - fa[sel]), ta[sel]))


def rmse(t: npt.ArrayLike, f_i: npt.ArrayLike, f_d: float, *, t0: float = 0.0) -> float:
    """RMSE (N), Eq. 65: sqrt(mean (f_d - f_I)^2) over the samples of [t0, end]."""
    ta, fa = _arrays(t, f_i)
    d = f_d - fa[ta >= t0]
    return float(math.sqrt(float(np.mean(d * d)))) if d.size else 0.0


@dataclass(frozen=True)
class ForceMetrics:
    """The metrics of one run (units in the names); see the module docstring."""

    settling_time_s: float | None
    steady_state_error_N: float
    overshoot_pct: float
    iae_Ns: float
    rmse_N: float
    steady_state_max_error_N: float
    peak_f_I_N: float
    reached_f_d: bool
    settled: bool
    f_d_N: float
    t0_s: float
    settle_window_end_s: float
    steady_window_s: float

    def as_dict(self) -> dict[str, float | bool | None]:
        """The metrics as a plain dict (JSON-ready; a missing settling time is None)."""
        return dict(asdict(self))


def force_metrics(t: npt.ArrayLike, f_i: npt.ArrayLike, f_d: float, *, t0: float = 0.0,
                  t_dist: float | None = None, band: float = BAND,
                  steady_window: float = STEADY_WINDOW) -> ForceMetrics:
    """All metrics of a run of f_I(t) against f_d.

    Parameters
    ----------
    t, f_i
        Sample times (s) and the tracked internal force (N).
    f_d
        Desired internal force (N).
    t0
        Start of the metric window (s).
    t_dist
        Onset of the first disturbance (s): end of the settling window; None: no push.
    band
        Settling band as a fraction of f_d.
    steady_window
        Length of the steady window (s).
    """
    ta, fa = _arrays(t, f_i)
    end = float(ta[-1]) + 1e-12 if t_dist is None or t_dist > ta[-1] else float(t_dist)
    ts = settling_time(ta, fa, f_d, t0=t0, t_end=end, band=band)
    over, reached = overshoot_pct(ta, fa, f_d, t0=t0, t_end=end)
    sse, sse_max = steady_state_error(ta, fa, f_d, window=steady_window)
    sel = ta >= t0
    return ForceMetrics(
        settling_time_s=ts,
        steady_state_error_N=sse,
        overshoot_pct=over,
        iae_Ns=iae(ta, fa, f_d, t0=t0),
        rmse_N=rmse(ta, fa, f_d, t0=t0),
        steady_state_max_error_N=sse_max,
        peak_f_I_N=float(fa[sel].max()) if np.any(sel) else math.nan,
        reached_f_d=reached,
        settled=ts is not None,
        f_d_N=float(f_d),
        t0_s=float(t0),
        settle_window_end_s=float(min(end, float(ta[-1]))),
        steady_window_s=float(steady_window if ta[-1] - ta[0] >= 2 * steady_window
                              else 0.5 * (ta[-1] - ta[0])),
    )


@dataclass(frozen=True)
class PushResponse:
    """The response of the true squeeze to one push (see the module docstring).

    Attributes
    ----------
    t0_s : float
        Onset of the push (s).
    force_N : float
        Peak push force along +Z of {W} (N).
    peak_deviation_N : float
        Largest |f_true - f_d| (N) from the onset to the next push (or the end).
    recovery_time_s : float or None
        Time (s) from the onset until f_true is back in the band for good (within the
        push's window); 0 if it never left; None if the window ends outside the band.
    """

    t0_s: float
    force_N: float
    peak_deviation_N: float
    recovery_time_s: float | None


def push_response(t: npt.ArrayLike, f_true: npt.ArrayLike, f_d: float, t0: float,
                  t_next: float | None, *, force: float = 0.0,
                  band: float = BAND) -> PushResponse:
    """The peak deviation (N) and recovery time (s) of f_true after a push at ``t0`` (s).

    The window is [t0, t_next) (t_next None: to the last sample).
    """
    ta, fa = _arrays(t, f_true)
    end = ta[-1] + 1e-12 if t_next is None else t_next
    sel = (ta >= t0 - 1e-12) & (ta < end)
    ts, fs = ta[sel], fa[sel]
    if ts.size == 0:
        return PushResponse(float(t0), float(force), 0.0, None)
    err = np.abs(fs - f_d)
    inside = err <= band * abs(f_d)
    if not inside[-1]:
        rec = None
    else:
        out = np.flatnonzero(~inside)
        rec = 0.0 if out.size == 0 else float(ts[int(out[-1]) + 1] - t0)
    return PushResponse(float(t0), float(force), float(err.max()), rec)


@dataclass(frozen=True)
class ControlMetrics:
    """The control metrics of one run (units in the names); see the module docstring."""

    noise_floor_N: float
    noise_sd_N: float
    steady_state_error_true_N: float
    steady_state_error_measured_N: float
    band_entry_s: float | None
    iae_approach_Ns: float
    iae_hold_Ns: float | None
    rmse_approach_N: float
    rmse_hold_N: float | None
    pushes: tuple[PushResponse, ...]

    def as_dict(self) -> dict[str, float | None]:
        """The metrics as a flat JSON-ready dict.

        The scalars, then ``push<k>_t0_s``, ``push<k>_peak_deviation_N`` and
        ``push<k>_recovery_time_s`` for k = 1, 2, ..., and the worst push
        (``push_peak_deviation_max_N``, ``push_recovery_time_max_s``: None when a push did not
        recover, or when there is no push).
        """
        out: dict[str, float | None] = {
            k: v for k, v in asdict(self).items() if k != "pushes"}
        for k, p in enumerate(self.pushes, start=1):
            out[f"push{k}_t0_s"] = p.t0_s
            out[f"push{k}_peak_deviation_N"] = p.peak_deviation_N
            out[f"push{k}_recovery_time_s"] = p.recovery_time_s
        if self.pushes:
            out["push_peak_deviation_max_N"] = max(p.peak_deviation_N for p in self.pushes)
            recs = [p.recovery_time_s for p in self.pushes]
            out["push_recovery_time_max_s"] = (None if any(r is None for r in recs)
                                               else max(r for r in recs if r is not None))
        else:
            out["push_peak_deviation_max_N"] = None
            out["push_recovery_time_max_s"] = None
        return out


def _split(ta: np.ndarray, err: np.ndarray, sel: np.ndarray) -> tuple[float, float | None]:
    """IAE (N s) and RMSE (N) of ``err`` on the samples ``sel`` (RMSE None if none)."""
    ts, es = ta[sel], err[sel]
    if es.size == 0:
        return 0.0, None
    area = float(np.trapezoid(np.abs(es), ts)) if es.size >= 2 else 0.0
    return area, float(math.sqrt(float(np.mean(es * es))))


def control_metrics(t: npt.ArrayLike, f_i: npt.ArrayLike, f_true: npt.ArrayLike, f_d: float,
                    *, pushes: tuple[tuple[float, float], ...] = (), band: float = BAND,
                    steady_window: float = STEADY_WINDOW) -> ControlMetrics:
    """The control metrics of a run (module docstring).

    Parameters
    ----------
    t, f_i, f_true
        Sample times (s), measured tracked force f_I (N) and the plant's true squeeze (N),
        of the same length.
    f_d
        Desired internal force (N).
    pushes
        (onset t0 in s, peak force in N) of each push, any order; those starting after the
        last sample are left out.
    band
        Band as a fraction of f_d.
    steady_window
        Length of the steady window (s), as for :func:`steady_state_error`.
    """
    ta, fa = _arrays(t, f_i)
    _, ft = _arrays(ta, f_true)
    span = ta[-1] - ta[0]
    w = steady_window if span >= 2.0 * steady_window else 0.5 * span
    st = ta >= ta[-1] - w
    gap = fa[st] - ft[st]
    err = f_d - ft
    inside = np.abs(err) <= band * abs(f_d)
    first = np.flatnonzero(inside)
    t_in = float(ta[first[0]]) if first.size else None
    hold = ta >= t_in if t_in is not None else np.zeros_like(inside)
    iae_a, rmse_a = _split(ta, err, ~hold)
    iae_h, rmse_h = _split(ta, err, hold)
    starts = sorted((float(p0), float(fp)) for p0, fp in pushes if p0 <= ta[-1])
    resp = tuple(
        push_response(ta, ft, f_d, p0, starts[k + 1][0] if k + 1 < len(starts) else None,
                      force=fp, band=band)
        for k, (p0, fp) in enumerate(starts))
    return ControlMetrics(
        noise_floor_N=float(np.mean(np.abs(gap))),
        noise_sd_N=float(np.std(gap)),
        steady_state_error_true_N=float(np.mean(np.abs(err[st]))),
        steady_state_error_measured_N=float(np.mean(np.abs(f_d - fa[st]))),
        band_entry_s=t_in,
        iae_approach_Ns=iae_a,
        iae_hold_Ns=iae_h if t_in is not None else None,
        rmse_approach_N=rmse_a if rmse_a is not None else 0.0,
        rmse_hold_N=rmse_h,
        pushes=resp,
    )


@dataclass(frozen=True)
class StabilityMargin:
    """The margin of the paper's Lyapunov condition along a run (module docstring).

    Attributes
    ----------
    lyap_margin_min : float or None
        Smallest margin min(α₁, α₂) over the active cycles (1/s).
    lyap_violated_share : float or None
        Share of the active cycles with a margin <= 0 (0-1).
    lyap_first_violation_s : float or None
        Time of the first active cycle with a margin <= 0 (s); None if there is none.
    """

    lyap_margin_min: float | None
    lyap_violated_share: float | None
    lyap_first_violation_s: float | None

    def as_dict(self) -> dict[str, float | None]:
        """The values as a plain JSON-ready dict."""
        return dict(asdict(self))


NO_MARGIN = StabilityMargin(None, None, None)
"""What a method without the condition (CIC, VDIC, VSIC) or a run without an active cycle
reports."""


def stability_margin(t: npt.ArrayLike, margin: npt.ArrayLike,
                     active: npt.ArrayLike | None = None) -> StabilityMargin:
    """Minimum, share violated and first violation of the Lyapunov margin (module docstring).

    Parameters
    ----------
    t, margin
        Sample times (s) and the margin min(α₁, α₂) of each cycle (1/s), same length.
    active
        Booleans, the cycles to count (default: all); no active cycle gives :data:`NO_MARGIN`.
    """
    ta, ma = _arrays(t, margin)
    sel = np.ones(ta.shape, dtype=bool) if active is None else np.asarray(active, dtype=bool)
    if sel.shape != ta.shape:
        raise ValueError("active must have the length of t")
    if not np.any(sel):
        return NO_MARGIN
    ts, ms = ta[sel], ma[sel]
    bad = ms <= 0.0
    first = np.flatnonzero(bad)
    return StabilityMargin(
        lyap_margin_min=float(ms.min()),
        lyap_violated_share=float(np.count_nonzero(bad)) / float(ms.size),
        lyap_first_violation_s=float(ts[first[0]]) if first.size else None,
    )
