"""The same campaign on two plants, side by side: one markdown table from two results.json.

``python -m modelgen.experiments.plant_compare A/results.json B/results.json`` prints, for every
case both runs hold, the five metrics of the paper's tables, the RMSE of the true squeeze, the
push response (the true squeeze's peak deviation in the 5 s after a push beside its floor, the
same 5 s before the first push; the change of K(t)) and whether the object dropped, each cell
"A / B", then both runs' wall times.

``python -m modelgen.experiments.plant_compare --run OUT`` runs the circle campaign (the C
backend, ``--no-variants``: the four methods and the comparator rows of
:data:`modelgen.experiments.campaign.ROW_LABELS`) on the analytic plant
into ``OUT/analytic`` and on MuJoCo into ``OUT/mujoco``, then writes ``OUT/campaign_mujoco.md``
(:func:`page_markdown`): how ``make results`` writes ``docs/results/campaign_mujoco.md`` and
``docs/results/campaign_table_mujoco.md`` (``OUT/mujoco/table.md``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from modelgen.errors import NnvsicError

__all__ = ["compare_markdown", "main"]

_KEYS = (("settling_time_s", "settling (s)", 2), ("steady_state_error_N", "steady error (N)", 2),
         ("overshoot_pct", "overshoot (%)", 1), ("iae_Ns", "IAE (N s)", 0),
         ("rmse_N", "RMSE (N)", 2), ("rmse_true_N", "RMSE true squeeze (N)", 2),
         ("push_peak_true_N", "push peak, true (N)", 3),
         ("push_floor_true_N", "push floor, true (N)", 3),
         ("push_k_change_Npm", "K change at push (N/m)", 0))


def _load(path: Path) -> dict[str, Any]:
    try:
        return dict(json.loads(path.read_text()))
    except (OSError, ValueError) as exc:
        raise NnvsicError(f"cannot read {path}: {exc}") from exc


def _cell(x: Any, digits: int) -> str:
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{float(x):.{digits}f}"


def compare_markdown(a: dict[str, Any], b: dict[str, Any]) -> str:
    """The side-by-side table of two campaign results (``results.json`` documents)."""
    name_a, name_b = a.get("plant", "analytic"), b.get("plant", "analytic")
    by_b = {(c["object"], c["trajectory"], c["label"]): c for c in b["cases"]}
    head = "| object | trajectory | method | " + " | ".join(k[1] for k in _KEYS) + " | dropped |"
    rule = "| --- | --- | --- | " + " | ".join("---" for _ in _KEYS) + " | --- |"
    out = [f"Each cell: `{name_a}` plant / `{name_b}` plant (— : not settled).", "", head,
           rule]
    for ca in a["cases"]:
        key = (ca["object"], ca["trajectory"], ca["label"])
        cb = by_b.get(key)
        if cb is None:
            continue
        ma, mb = ca["metrics"], cb["metrics"]
        cells = [f"{_cell(ma.get(k), d)} / {_cell(mb.get(k), d)}" for k, _, d in _KEYS]
        drop = f"{_cell(ma.get('dropped'), 0)} / {_cell(mb.get('dropped'), 0)}"
        out.append(f"| {key[0]} | {key[1]} | {key[2]} | " + " | ".join(cells) + f" | {drop} |")
    out += ["", f"Wall time of the whole campaign: {a.get('wall_time_s', 0.0):.0f} s "
            f"(`{name_a}`, {a.get('jobs')} jobs), {b.get('wall_time_s', 0.0):.0f} s "
            f"(`{name_b}`, {b.get('jobs')} jobs), backend `{a.get('backend')}`."]
    return "\n".join(out)


PAGE_HEAD = """# The circle campaign on both plants: ours (analytic) beside MuJoCo

`nnvsic campaign --trajectories circle --no-variants --jobs 2 --plant analytic|mujoco`
(the C backend, the campaign's settings: sensor noise and bias, the pushes of each object,
90 s per case; one seed, 0, without the per-seed draws of the analytic campaign: MuJoCo runs
on the Python loop, the analytic plant on the compiled one; the wall times are at the end). The MuJoCo run's own table, with the paper's values, is
[campaign_table_mujoco.md](campaign_table_mujoco.md); the analytic one (both trajectories,
over seeds) is [campaign_table.md](campaign_table.md). Written by `make results`
(`python -m modelgen.experiments.plant_compare --run OUT`).
"""  # noqa: E501  (the page's text, as committed in docs/results)


def page_markdown(a: dict[str, Any], b: dict[str, Any]) -> str:
    """The page of ``docs/results/campaign_mujoco.md``: :data:`PAGE_HEAD`, then the table."""
    return PAGE_HEAD + "\n" + compare_markdown(a, b) + "\n"


def run_both(out: Path, jobs: int = 2) -> Path:
    """Run the circle campaign on both plants into ``out`` and write the page; its path."""
    from modelgen.experiments.campaign import campaign_cases, run_campaign

    cases = campaign_cases(trajectories=("circle",), variants=False)
    for plant in ("analytic", "mujoco"):
        run_campaign(out / plant, jobs=jobs, cases=cases, plant=plant, progress=False)
    page = out / "campaign_mujoco.md"
    page.write_text(page_markdown(_load(out / "analytic" / "results.json"),
                                  _load(out / "mujoco" / "results.json")))
    return page


def main(argv: list[str] | None = None) -> int:
    """Print the comparison of the two ``results.json`` named, or ``--run OUT`` (docstring)."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) == 2 and args[0] == "--run":
        try:
            print(f"wrote {run_both(Path(args[1]))}")
        except NnvsicError as exc:
            sys.stderr.write(f"nnvsic: error: {exc}\n")
            return 2
        return 0
    if len(args) != 2:
        sys.stderr.write("usage: python -m modelgen.experiments.plant_compare A/results.json "
                         "B/results.json | --run OUT\n")
        return 2
    try:
        print(compare_markdown(_load(Path(args[0])), _load(Path(args[1]))))
    except NnvsicError as exc:
        sys.stderr.write(f"nnvsic: error: {exc}\n")
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
