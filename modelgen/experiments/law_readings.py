"""The readings of the paper's Eq. 27-28 side by side: does each track, and what K(t) looks like.

Eq. 27-28 of the paper can be read in several consistent ways (docs/paper.md, "K(t) and the
readings of Eq. 27-28"): the sign of the beta_2 term (+ as printed, - to descend 1/2 df^2),
what the Gamma term multiplies (e' in Eq. 28 and the proof, e-hat in the text after Eq. 27),
what the WNN's output is (the force term F-hat = K(t) e of Eq. 28, or the stiffness K(t) of
Section 5's sentence "the output of the NN was the stiffness"), and the rest of the law as
printed (leakage to 0, no projection, every rate 1) or ours. :data:`READINGS` names each
combination that we run; :func:`run_readings` runs them on the four objects of Table 1 along
the circle (the compiled loop, the default scene, nothing else changed) and
:func:`readings_markdown` writes the table of docs/paper.md; :func:`k_plot` draws K(t).

Run ``python -m modelgen.experiments.law_readings --out DIR`` to write ``DIR/readings.md`` and
``DIR/k_readings.png`` (about 40 cases of 90 s, some seconds of CPU).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from modelgen.contract import ControllerLike
from modelgen.cycle_layout import default_params
from modelgen.errors import NnvsicError
from modelgen.experiments.case import run_case
from modelgen.experiments.tracking import tracked
from modelgen.sim.loop import make_controller
from modelgen.sim.scenarios import OBJECTS
from modelgen.sim.trace import Trace

__all__ = ["EQ28_READING", "READINGS", "Reading", "ReadingRow", "k_plot", "main",
           "reading_params", "readings_markdown", "run_readings"]


@dataclass(frozen=True)
class Reading:
    """One reading of Eq. 27-28.

    Attributes
    ----------
    sign : str
        Sign of the beta_2 term: ``+`` as printed, ``-`` descent.
    error : str
        What the Gamma term multiplies: ``e'`` or ``e``.
    output : str
        The WNN's output: ``force`` (F-hat = K(t) e) or ``stiffness`` (K(t)).
    rest : str
        ``printed`` (leak to 0, no projection, rates 1) or ``ours`` (leak to theta0,
        projection, per-block rates).
    config : mapping
        The ``[nnvsic]`` fields that the reading changes.
    params : mapping
        The ``params`` fields it sets beyond them (``nnvsic_sign``).
    """

    sign: str
    error: str
    output: str
    rest: str
    config: Mapping[str, Any] = field(default_factory=dict)
    params: Mapping[str, float] = field(default_factory=dict)


_EXACT = {"law": "paper_exact"}

READINGS: dict[str, Reading] = {
    "ours": Reading("-", "e'", "force", "ours"),
    "printed-sign": Reading("+", "e'", "force", "ours", params={"nnvsic_sign": 1.0}),
    "eq28": Reading("+", "e'", "force", "printed", config=_EXACT),
    "eq28-descent": Reading("-", "e'", "force", "printed", config=_EXACT,
                            params={"nnvsic_sign": -1.0}),
    "offset": Reading("-", "e", "force", "ours", config={"error_term": "offset"}),
    "offset-printed-sign": Reading("+", "e", "force", "ours", config={"error_term": "offset"},
                                   params={"nnvsic_sign": 1.0}),
    "eq28-offset": Reading("+", "e", "force", "printed",
                           config={**_EXACT, "error_term": "offset"}),
    "stiffness": Reading("-", "e'", "stiffness", "ours", config={"output": "stiffness"}),
    "stiffness-printed-sign": Reading("+", "e'", "stiffness", "ours",
                                      config={"output": "stiffness"}, params={"nnvsic_sign": 1.0}),
    "eq28-stiffness": Reading("+", "e'", "stiffness", "printed",
                              config={**_EXACT, "output": "stiffness"}),
}
"""Reading name -> :class:`Reading`; ``ours`` is the default law."""

EQ28_READING = "eq28"
"""The reading that follows Eq. 28 most closely: every sign and term as printed."""


def reading_params(ctrl: ControllerLike, name: str) -> dict[str, Any]:
    """The ``params`` fields of ``ctrl`` that the reading ``name`` changes, with their values.

    Raises
    ------
    NnvsicError
        For an unknown reading.
    """
    if name not in READINGS:
        raise NnvsicError(f"unknown reading '{name}' (known: {', '.join(READINGS)})")
    r = READINGS[name]
    cfg = ctrl.cfg
    cfg2 = dataclasses.replace(cfg, nnvsic=dataclasses.replace(cfg.nnvsic, **r.config))
    lay = ctrl.layout.params
    base = lay.unpack(default_params(cfg, ctrl.arms))
    var = lay.unpack(default_params(cfg2, ctrl.arms))
    out: dict[str, Any] = {k: var[k] for k in base if not np.array_equal(base[k], var[k])}
    out.update({k: np.array([v]) for k, v in r.params.items()})
    return out


@dataclass
class ReadingRow:
    """One reading on one object: the verdict and what K(t) did (N/m).

    ``band_entry_s`` counts from the start of the squeeze (the lifecycle's SQUEEZE phase, where
    Fig. 24's curve starts), ``k_at_1s`` is K 1 s into it, ``k_max_10s`` the largest K of the
    first 10 s of the run. ``lyap_min`` (1/s) and ``lyap_violated`` (0-1) are the smallest
    margin of the paper's Lyapunov condition and the share of cycles that violate it
    (:func:`modelgen.experiments.metrics.stability_margin`).
    """

    reading: str
    obj: str
    tracked: bool
    failure: str
    band_entry_s: float | None
    k_at_1s: float
    k_max_10s: float
    k_min: float
    k_end: float
    trace: Trace
    lyap_min: float | None = None
    lyap_violated: float | None = None


def run_readings(names: Sequence[str] = tuple(READINGS),
                 objects: Sequence[str] = tuple(OBJECTS)) -> list[ReadingRow]:
    """Run each reading on each object along the circle (compiled loop, 90 s)."""
    ctrl = make_controller("c", "nnvsic")
    params0 = np.array(ctrl.params, dtype=float)
    rows = []
    for name in names:
        params = reading_params(ctrl, name)
        for obj in objects:
            ctrl.params = params0.copy()  # no case sees the last one's
            res = run_case(obj, "circle", "nnvsic", backend="c", controller=ctrl,
                           params=params)
            v = tracked(res.trace, res.scenario, res.metrics)
            t, k = res.trace["t"], res.trace["K"]
            squeeze = res.metrics["squeeze_phase_s"] or 0.0  # Fig. 24's t = 0: the squeeze
            rows.append(ReadingRow(
                reading=name, obj=obj, tracked=v.tracked, failure=v.failure,
                band_entry_s=(None if res.metrics["band_entry_s"] is None
                              else res.metrics["band_entry_s"] - squeeze),
                k_at_1s=float(k[min(len(t) - 1, int(np.searchsorted(t, squeeze + 1.0)))]),
                k_max_10s=float(np.max(k[t <= 10.0])), k_min=float(np.min(k)),
                k_end=float(np.mean(k[t >= t[-1] - 10.0])), trace=res.trace,
                lyap_min=res.metrics["lyap_margin_min"],
                lyap_violated=res.metrics["lyap_violated_share"]))
    return rows


def _k(x: float) -> str:
    return f"{x:,.0f}"


def _margin(x: float) -> str:
    """A margin (1/s): whole numbers when large, three decimals near the bound 0."""
    return f"{x:,.0f}" if abs(x) >= 10.0 else f"{x:.3f}"


def readings_markdown(rows: Sequence[ReadingRow]) -> str:
    """The table: one row per reading, the verdicts over the objects and K(t) of each."""
    head = ("| reading | β₂ term | Γ term | WNN output | rest of the law | tracked | "
            "band entry (s from the squeeze) | K 1 s into the squeeze (N/m) | "
            "largest K in 0-10 s | smallest K | K, last 10 s | Lyapunov margin min (1/s) | "
            "cycles violating it |")
    out = [head, "| --- |" + " --- |" * 12]
    names = list(dict.fromkeys(r.reading for r in rows))
    for name in names:
        rd = READINGS[name]
        rs = [r for r in rows if r.reading == name]
        ok = [r.obj for r in rs if r.tracked]
        fails = sorted({r.failure for r in rs if not r.tracked})
        verdict = f"{len(ok)}/{len(rs)}" + (f" ({', '.join(fails)})" if fails else "")
        entries = [r.band_entry_s for r in rs if r.band_entry_s is not None]
        entry = (f"{min(entries):.1f}-{max(entries):.1f}" if entries else "never")

        def span(vals: list[float]) -> str:
            return f"{_k(min(vals))} … {_k(max(vals))}"

        def share(vals: list[float | None]) -> str:
            got = [v for v in vals if v is not None]
            if not got:
                return "—"
            return f"{100 * min(got):.1f} … {100 * max(got):.1f} %"

        margins = [r.lyap_min for r in rs if r.lyap_min is not None]

        out.append(
            f"| `{name}` | {'+β₂ΓᵀΔf' if rd.sign == '+' else '−β₂ΓᵀΔf'} | "
            f"Γᵀ{'ė' if rd.error == chr(101) + chr(39) else 'e'} | {rd.output} | {rd.rest} | "
            f"{verdict} | {entry} | {span([r.k_at_1s for r in rs])} | "
            f"{span([r.k_max_10s for r in rs])} | {span([r.k_min for r in rs])} | "
            f"{span([r.k_end for r in rs])} | "
            f"{_margin(min(margins)) + ' … ' + _margin(max(margins)) if margins else '—'} | "
            f"{share([r.lyap_violated for r in rs])} |")
    return "\n".join(out) + "\n"


def k_plot(rows: Sequence[ReadingRow], path: Path,
           names: Sequence[str] = (EQ28_READING, "printed-sign", "ours")) -> Path:
    """K(t) of the readings ``names`` on every object, one panel per reading (Fig. 24)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(names), 1, figsize=(8.0, 3.0 * len(names)), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, names, strict=True):
        for r in rows:
            if r.reading != name:
                continue
            t = r.trace["t"]
            verdict = "tracked" if r.tracked else r.failure
            ax.plot(t, r.trace["K"], lw=1.0, label=f"{r.obj} ({verdict})")
        rd = READINGS[name]
        ax.set_title(f"K(t), reading `{name}`: {'+' if rd.sign == '+' else '−'}β₂ term, "
                     f"Γᵀ{'ė' if rd.error == chr(101) + chr(39) else 'e'}, output {rd.output}, "
                     f"rest {rd.rest}", fontsize=9)
        ax.set_ylabel("K (N/m)")
        ax.axhline(13500.0, color="grey", ls=":", lw=0.8)
        ax.text(1.0, 13500.0, "Fig. 24 starts at 13,500", fontsize=7, va="bottom",
                color="grey")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Write readings.md and k_readings.png (``python -m modelgen.experiments.law_readings``)."""
    ap = argparse.ArgumentParser(prog="python -m modelgen.experiments.law_readings",
                                 description="run the readings of Eq. 27-28")
    ap.add_argument("--out", required=True, help="output folder (created)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    try:
        if out.exists() and not out.is_dir():
            raise NnvsicError(f"--out {out} is not a folder")
        out.mkdir(parents=True, exist_ok=True)
        rows = run_readings()
    except NnvsicError as exc:
        print(f"readings: error: {exc}", file=sys.stderr)
        return 2
    (out / "readings.md").write_text(readings_markdown(rows))
    k_plot(rows, out / "k_readings.png")
    print(f"wrote {out / 'readings.md'} and {out / 'k_readings.png'}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
