"""The same campaign on two plants, side by side: one markdown table from two results.json.

``python -m modelgen.experiments.plant_compare A/results.json B/results.json`` prints, for every
case both runs hold, the five metrics of the paper's tables, the RMSE of the true squeeze and
whether the object dropped, each cell "A / B", then both runs' wall times. It is how
``docs/results/campaign_mujoco.md`` is written (analytic plant beside MuJoCo).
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
         ("rmse_N", "RMSE (N)", 2), ("rmse_true_N", "RMSE true squeeze (N)", 2))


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


def main(argv: list[str] | None = None) -> int:
    """Print the comparison of the two ``results.json`` named on the command line."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        sys.stderr.write("usage: python -m modelgen.experiments.plant_compare A/results.json "
                         "B/results.json\n")
        return 2
    try:
        print(compare_markdown(_load(Path(args[0])), _load(Path(args[1]))))
    except NnvsicError as exc:
        sys.stderr.write(f"nnvsic: error: {exc}\n")
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
