"""The ``nnvsic simulate``, ``campaign`` and ``sweep`` subcommands (added to ``modelgen.cli``).

SIGINT during a campaign or a sweep prints one line (how many cases are kept for
``--resume``) and returns 130; during ``simulate`` nothing is written.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path
from typing import Any

from modelgen.cycle_layout import METHODS
from modelgen.errors import NnvsicError
from modelgen.sim.scenarios import OBJECTS
from modelgen.sim.trajectories import TRAJECTORIES

__all__ = ["add_sim_commands"]

_SUMMARY = ("settling_time_s", "steady_state_error_N", "overshoot_pct", "iae_Ns", "rmse_N",
            "contact_time_s", "dropped", "status_min", "wall_time_s")


def _pairs(items: list[str] | None, flag: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise NnvsicError(f"{flag} expects NAME=VALUE, got '{item}'")
        out[key.strip()] = value.strip()
    return out


def _params(items: list[str] | None) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, raw in _pairs(items, "--param").items():
        try:
            value = json.loads(raw)
        except json.JSONDecodeError as exc:
            raise NnvsicError(f"--param {key}: '{raw}' is not a number or a list") from exc
        out[key] = value
    return out


def _positive(name: str, value: float | None, strict: bool = True) -> None:
    if value is None:
        return
    bad = not math.isfinite(value) or (value <= 0.0 if strict else value < 0.0)
    if bad:
        raise NnvsicError(f"{name} must be {'> 0' if strict else '>= 0'}, got {value:g}")


def _check_config(path: str | None) -> None:
    if path is not None and not Path(path).is_file():
        raise NnvsicError(f"config file not found: {path}")


SIMULATE_FILES = ("metrics.json", "trace.csv", "force.png", "stiffness.png", "object.png",
                  "tools_3d.png")
"""Files that ``simulate`` writes into ``--out``."""


def _cmd_simulate(args: argparse.Namespace) -> int:
    from modelgen.sim.output import OutputLock, Staging, check_out
    from modelgen.sim.run import run_case, write_case

    _positive("--duration", args.duration)
    _positive("--stiffness", args.stiffness)
    _positive("--width", args.width)
    _positive("--width-estimate", args.width_estimate)
    _positive("--force", args.force, strict=False)
    _check_config(args.config)
    overrides = _pairs(args.set, "--set")
    params = _params(args.param)
    out = Path(args.out)
    check_out(out, SIMULATE_FILES)
    try:
        with OutputLock(out, "simulate"):
            res = run_case(args.object, args.trajectory, args.method, backend=args.backend,
                           config=args.config, duration=args.duration, seed=args.seed,
                           stiffness=args.stiffness, width=args.width,
                           width_estimate=args.width_estimate, force=args.force,
                           overrides=overrides, params=params, plant=args.plant)
            with Staging(out) as stage:
                write_case(res, stage.path, plots=not args.no_plots)
                paths = stage.commit(last=("metrics.json",))
    except KeyboardInterrupt:
        print(f"nnvsic: interrupted: nothing written into {out}", file=sys.stderr)
        return 130
    m = res.metrics
    print(f"{args.object} / {args.trajectory} / {args.method} ({args.backend} backend), "
          f"{res.scenario.duration:g} s simulated, f_d = {res.scenario.f_d:g} N")
    for key in _SUMMARY:
        v = m.get(key)
        shown = "not settled" if v is None and key == "settling_time_s" else (
            f"{v:.4g}" if isinstance(v, float) else str(v))
        print(f"  {key:<22} {shown}")
    print(f"wrote {len(paths)} files into {out}")
    return 0


def _interrupted(out: Path) -> int:
    """One line after SIGINT: what is kept, how to go on; exit status 130."""
    from modelgen.sim.output import CaseStore

    folder = out / "cases"
    n = len([p for p in folder.glob("*.json") if p.name != CaseStore.RUN]) \
        if folder.is_dir() else 0
    if n:
        print(f"nnvsic: interrupted: {n} finished cases kept in {folder} (incomplete: no "
              "table, CSV or figure written); rerun with --resume to finish", file=sys.stderr)
    else:
        print(f"nnvsic: interrupted: no case finished, nothing kept in {out}", file=sys.stderr)
    return 130


def _check_jobs(args: argparse.Namespace) -> None:
    if args.jobs < 1:
        raise NnvsicError(f"--jobs must be >= 1, got {args.jobs}")
    if args.jobs > 256:
        raise NnvsicError(f"--jobs must be <= 256, got {args.jobs}")
    if args.scheduler is not None and not args.scheduler.strip():
        raise NnvsicError("--scheduler expects an address such as tcp://host:8786")
    if args.seed < 0:
        raise NnvsicError(f"--seed must be >= 0, got {args.seed}")


def _cmd_campaign(args: argparse.Namespace) -> int:
    from modelgen.sim.campaign import campaign_cases, run_campaign

    _positive("--duration", args.duration)
    _check_config(args.config)
    _check_jobs(args)
    cases = campaign_cases(objects=args.objects or tuple(OBJECTS),
                           trajectories=args.trajectories or TRAJECTORIES,
                           methods=args.methods or METHODS, variants=not args.no_variants)
    out = Path(args.out)
    try:
        run_campaign(out, backend=args.backend, config=args.config, duration=args.duration,
                     seed=args.seed, jobs=args.jobs, cases=cases,
                     overrides=_pairs(args.set, "--set"), progress=not args.quiet,
                     scheduler=args.scheduler, resume=args.resume, plant=args.plant)
    except KeyboardInterrupt:
        return _interrupted(out)
    print(f"{len(cases)} cases: wrote {out / 'table.md'}, {out / 'results.json'} and the plots")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from modelgen.sim.sweep import make_settings, run_sweep, sweep_cases

    _check_config(args.config)
    _check_jobs(args)
    methods = None
    if args.methods is not None:
        methods = [m.strip() for m in args.methods.split(",")]
        if any(not m for m in methods):
            raise NnvsicError(f"--methods expects a comma-separated list, got '{args.methods}'")
    settings = make_settings(methods=methods, stiffness=args.stiffness,
                             width_error=args.width_error, trajectory=args.trajectory,
                             plant=args.plant, backend=args.backend, config=args.config,
                             duration=args.duration, seed=args.seed)
    out = Path(args.out)
    try:
        records = run_sweep(out, settings, jobs=args.jobs, scheduler=args.scheduler,
                            resume=args.resume, progress=not args.quiet)
    except KeyboardInterrupt:
        return _interrupted(out)
    n = len(sweep_cases(settings))
    print(f"{n} cases ({len(settings.labels)} methods x {len(settings.stiffness)} stiffnesses "
          f"x {len(settings.width_errors)} width errors): wrote {out / 'sweep.csv'} and the "
          "heat maps")
    for label in settings.labels:
        mine = [r for r in records if r["case"]["method"] == label]
        ok = sum(1 for r in mine if r["verdict"]["tracked"])
        print(f"  {label:<14} tracked {ok:>4}/{len(mine)}")
    return 0


_NEGATIVE_GRID = re.compile(r"^-\d*\.?\d+([eE][-+]?\d+)?(:.*)?$")
"""Values such as ``-0.03:0.03:7`` are arguments, not options (argparse's default sees an
option in anything that starts with '-' and is not a plain number)."""


def add_sim_commands(sub: Any) -> None:
    """Add ``simulate``, ``campaign`` and ``sweep`` to the subparsers ``sub`` of ``nnvsic``."""
    s = sub.add_parser("simulate", help="one closed-loop experiment: metrics, trace, plots")
    s.add_argument("--object", required=True, choices=tuple(OBJECTS))
    s.add_argument("--trajectory", required=True, choices=TRAJECTORIES)
    s.add_argument("--method", required=True, choices=METHODS)
    s.add_argument("--backend", default="c", choices=("c", "python"),
                   help="c: the compiled library (default); python: the reference")
    s.add_argument("--config", help="scene config (TOML); default: the 9-DOF scene")
    s.add_argument("--duration", type=float, help="simulated time in s (default 90)")
    s.add_argument("--stiffness", type=float, help="true object stiffness k_e in N/m")
    s.add_argument("--width", type=float, help="true object width along the squeeze axis, m")
    s.add_argument("--width-estimate", type=float, help="width told to the controller, m")
    s.add_argument("--force", type=float, help="desired internal force f_d in N")
    s.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    s.add_argument("--set", action="append", metavar="FIELD=VALUE",
                   help="any scenario field by dotted name, e.g. plant.obj.mu=0.4 (repeatable)")
    s.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="a controller params field, e.g. nn_B=5000 (repeatable)")
    s.add_argument("--no-plots", action="store_true", help="skip the PNG files")
    s.add_argument("--plant", default="analytic", help="plant model (default: analytic)")
    s.add_argument("--out", required=True, help="output folder")
    s.set_defaults(func=_cmd_simulate)

    c = sub.add_parser("campaign", help="4 methods x 4 objects x 2 trajectories: Tables 3-4")
    c.add_argument("--out", required=True, help="output folder")
    c.add_argument("--backend", default="c", choices=("c", "python"))
    c.add_argument("--config", help="scene config (TOML); default: the 9-DOF scene")
    c.add_argument("--duration", type=float, help="simulated time per case in s (default 90)")
    c.add_argument("--jobs", type=int, default=2,
                   help="local Dask worker processes (default 2; 1: in this process)")
    c.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    c.add_argument("--objects", nargs="+", choices=tuple(OBJECTS), help="subset of objects")
    c.add_argument("--trajectories", nargs="+", choices=TRAJECTORIES, help="subset")
    c.add_argument("--methods", nargs="+", choices=METHODS, help="subset of methods")
    c.add_argument("--no-variants", action="store_true",
                   help="skip the printed-law variants (nnvsic-paper, vsic-printed, vdic-nohold)")
    c.add_argument("--set", action="append", metavar="FIELD=VALUE",
                   help="a scenario field for every case (repeatable)")
    c.add_argument("--plant", default="analytic", help="plant model (default: analytic)")
    c.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster (e.g. tcp://host:8786)")
    c.add_argument("--resume", action="store_true",
                   help="finish an interrupted run in --out: rerun only missing or invalid cases")
    c.add_argument("--quiet", action="store_true", help="no progress bar")
    c.set_defaults(func=_cmd_campaign)

    from modelgen.sim.ablations import LABELS
    from modelgen.sim.sweep import DEFAULT_STIFFNESS, DEFAULT_WIDTH_ERROR

    w = sub.add_parser("sweep", help="every method and ablation over stiffness x width error")
    w._negative_number_matcher = _NEGATIVE_GRID
    w.add_argument("--out", required=True, help="output folder")
    w.add_argument("--methods", metavar="LIST",
                   help=f"comma-separated methods and ablations (default: all: "
                        f"{','.join(LABELS)})")
    w.add_argument("--stiffness", default=DEFAULT_STIFFNESS, metavar="LO:HI:N",
                   help=f"object stiffness grid in N/m, logarithmic (default {DEFAULT_STIFFNESS})")
    w.add_argument("--width-error", default=DEFAULT_WIDTH_ERROR, metavar="LO:HI:N",
                   help="width estimate minus true width in m, linear (default "
                        f"{DEFAULT_WIDTH_ERROR})")
    w.add_argument("--trajectory", default="circle", metavar="T",
                   help="circle (default) or rectangle")
    w.add_argument("--jobs", type=int, default=2,
                   help="local Dask worker processes (default 2; 1: in this process)")
    w.add_argument("--plant", default="analytic", metavar="P",
                   help="plant model (default: analytic)")
    w.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster (e.g. tcp://host:8786)")
    w.add_argument("--resume", action="store_true",
                   help="finish an interrupted run in --out: rerun only missing or invalid cases")
    w.add_argument("--backend", default="c", choices=("c", "python"))
    w.add_argument("--config", help="scene config (TOML); default: the 9-DOF scene")
    w.add_argument("--duration", type=float, help="simulated time per case in s (default 90)")
    w.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    w.add_argument("--quiet", action="store_true", help="no progress bar")
    w.set_defaults(func=_cmd_sweep)


if __name__ == "__main__":  # pragma: no cover
    sys.exit("use: nnvsic simulate|campaign|sweep")
