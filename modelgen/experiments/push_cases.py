"""Pushes that can reach the squeeze: along the squeeze axis, about the grasp normal, unequal arms.

The campaign's pushes act along Z of {W}; the arms follow the object's vertical motion, so they
barely move the squeeze (docs/simulation.md, "Pushes and the squeeze"). The paper's Fig. 14
shows its internal force 8.6 N over f_d at each push and blames position tracking errors on a
stiff box. This experiment runs the push kinds that load the grasp differently, each on the
circle, for the paper's four methods and the WNN frozen at θ₀, over :data:`SEEDS` seeds with
their draws (``modelgen.sim.draws``):

- ``squeeze``: two pushes along +y_O / -y_O (from arm 1 towards arm 2 and back), the campaign's
  peaks (20 N on the boxes at 35 s and 53 s, 3 N on the soft objects at 45 s and 60 s);
- ``twist``: two torques about the grasp normal y_O (1 N m on the boxes, 0.2 N m on the soft
  objects, same times);

each with equal servos, with arm 2's servos :data:`SLOW_FACTOR` times slower and
:data:`SLOWER_FACTOR` times slower (``plant.servo.tau_scale2``): the tracking error between the
arms that the paper names, at sizes chosen to show the mechanism and how much of it the paper's
8.6 N would take, not fitted to it.

``python -m modelgen.experiments.push_cases --out OUT`` runs them into ``OUT/<kind>_<servos>_
<class>/`` (a campaign folder each) and writes ``OUT/push_cases.md`` (:func:`page_markdown`):
how ``make results`` writes ``docs/results/push_cases.md``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from modelgen.errors import NnvsicError
from modelgen.experiments.campaign import (
    CaseSummary,
    _groups,
    _row_name,
    campaign_cases,
    failed,
    run_campaign,
    stat_cell,
)
from modelgen.sim.scenarios import HARD, SOFT

__all__ = ["LABELS", "PUSHES", "SERVOS", "page_markdown", "run_push_cases"]

LABELS = ("cic", "vdic", "vsic", "nnvsic", "nnvsic-frozen")
"""The rows: the paper's four methods and the WNN frozen at θ₀."""

SEEDS = 5
"""Seeds of every case (mean ± sd over them)."""

SLOW_FACTOR = 3.0
"""Factor on arm 2's servo time constant in the unequal-servo runs."""

SLOWER_FACTOR = 10.0
"""A larger factor: how far the arms would have to differ to near the paper's 8.6 N."""

PUSHES: dict[str, dict[str, str]] = {
    "squeeze": {"hard": '[[35.0, 2.0, 20.0, "squeeze"], [53.0, 2.0, -20.0, "squeeze"]]',
                "soft": '[[45.0, 2.0, 3.0, "squeeze"], [60.0, 2.0, -3.0, "squeeze"]]'},
    "twist": {"hard": '[[35.0, 2.0, 1.0, "twist"], [53.0, 2.0, -1.0, "twist"]]',
              "soft": '[[45.0, 2.0, 0.2, "twist"], [60.0, 2.0, -0.2, "twist"]]'},
}
"""The ``plant.pushes`` override of each kind, per object class."""

SERVOS: dict[str, dict[str, str]] = {
    "equal": {},
    "arm2-slow": {"plant.servo.tau_scale2": f"[{SLOW_FACTOR!r}]"},
    "arm2-10x": {"plant.servo.tau_scale2": f"[{SLOWER_FACTOR!r}]"},
}
"""The servo settings: equal arms, arm 2 :data:`SLOW_FACTOR` and :data:`SLOWER_FACTOR` times
slower."""

_COLUMNS = (("push_peak_true_N", "peak, true (N)", 3), ("push_floor_true_N", "floor, true (N)", 3),
            ("push_peak_measured_N", "peak, measured (N)", 3),
            ("push_floor_measured_N", "floor, measured (N)", 3),
            ("push_k_change_Npm", "K change (N/m)", 1), ("push_k_floor_Npm", "K floor (N/m)", 1),
            ("push_recovery_time_max_s", "recovery (s)", 2))


def run_push_cases(out: Path, jobs: int = 2, seeds: int = SEEDS) -> Path:
    """Run every push kind x servo setting x object class into ``out``; the page's path."""
    runs: list[tuple[str, str, list[CaseSummary]]] = []
    for kind, per_class in PUSHES.items():
        for servo, extra in SERVOS.items():
            for cls, objects in (("hard", HARD), ("soft", SOFT)):
                cases = campaign_cases(objects=objects, trajectories=("circle",),
                                       methods=LABELS, variants=False)
                sums = run_campaign(out / f"{kind}_{servo}_{cls}", jobs=jobs, cases=cases,
                                    overrides={"plant.pushes": per_class[cls], **extra},
                                    seeds=seeds, progress=False)
                runs.append((kind, servo, sums))
    page = out / "push_cases.md"
    page.write_text(page_markdown(runs, seeds))
    return page


def page_markdown(runs: Sequence[tuple[str, str, Sequence[CaseSummary]]], seeds: int) -> str:
    """The page: one table per push kind, a row per object, servo setting and method."""
    out = ["# Pushes along the squeeze axis and about the grasp normal", "",
           "`python -m modelgen.experiments.push_cases --out OUT` (written by `make results`): "
           "the circle, the C backend on the analytic plant, each cell the mean ± the sample "
           f"standard deviation over {seeds} seeds with their draws. Squeeze pushes: 20 N (boxes) "
           "and 3 N (soft objects) along +y_O, then along -y_O; twists: 1 N m and 0.2 N m about "
           "y_O, then back; both sin² over 2 s at the campaign's push times. `arm2-slow` and "
           f"`arm2-10x`: arm 2's servo time constant {SLOW_FACTOR:g} and {SLOWER_FACTOR:g} "
           "times arm 1's. Peaks are over the 5 s after "
           "each push (the worse push), floors the same statistic over the 5 s before the "
           "first push (docs/simulation.md, \"Metrics\"); a run that dropped the object shows "
           "\"failed\".", ""]
    head = ("| object | servos | method | tracked | "
            + " | ".join(h for _, h, _ in _COLUMNS) + " |")
    rule = "| --- | --- | --- | --- |" + " --- |" * len(_COLUMNS)
    for kind in PUSHES:
        out += [f"## {kind} pushes", "", head, rule]
        for k, servo, sums in runs:
            if k != kind:
                continue
            for group in _groups(sums).values():
                s = group[0]
                ok = sum(bool((x.verdict or {}).get("tracked")) for x in group)
                bad = failed(group)
                cells = ([bad] + ["—"] * (len(_COLUMNS) - 1) if bad
                         else [stat_cell(group, key, d) for key, _, d in _COLUMNS])
                out.append(f"| {s.scenario.label} | {servo} | {_row_name(s.case.label)} | "
                           f"{ok}/{len(group)} | " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    """``--out OUT``: run the push cases and write the page (module docstring)."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2 or args[0] != "--out":
        sys.stderr.write("usage: python -m modelgen.experiments.push_cases --out OUT\n")
        return 2
    try:
        print(f"wrote {run_push_cases(Path(args[1]))}")
    except NnvsicError as exc:
        sys.stderr.write(f"nnvsic: error: {exc}\n")
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
