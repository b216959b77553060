"""The ``nnvsic simulate``, ``campaign`` and ``sweep`` subcommands (added to ``modelgen.cli``).

SIGINT during a campaign or a sweep prints one line (how many cases are kept for
``--resume``) and returns 130; during ``simulate`` nothing is written.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Any

from modelgen.cli.args import (
    MAX_DURATION,
    MAX_WIDTH,
    TRAJECTORY_HELP,
    check_config_file,
    check_positive,
    check_seed,
    check_trajectory,
    chosen_object,
    parse_pairs,
    parse_params,
    user_objects,
    warn_rest_pose,
)
from modelgen.cycle_layout import METHODS
from modelgen.errors import NnvsicError
from modelgen.sim.plants import PLANTS
from modelgen.sim.scenarios import OBJECTS, ScenarioChoice, resolve_object
from modelgen.sim.trajectories import TRAJECTORIES, trajectory_label

ROW_LABELS = (*METHODS, "nnvsic-frozen", "nnvsic-trained", "cic-matched", "nnvsic-paper")
"""The campaign's table rows (``modelgen.experiments.campaign.ROW_LABELS``; kept here so that the
parser does not import the campaign)."""


ENGINES = ("auto", "c", "python")


_ENGINE_HELP = ("the loop: c (compiled plant and driver, C backend only), python (the Python "
                "plant, any backend) or auto (default: c when it can)")


_SUMMARY = ("settling_time_s", "steady_state_error_N", "overshoot_pct", "iae_Ns", "rmse_N",
            "contact_time_s", "dropped", "status_min", "warn_joint_limit_cycles",
            "warn_tracking_cycles", "track_err_max_m", "wall_time_s")


SIMULATE_FILES = ("metrics.json", "trace.csv", "force.png", "stiffness.png", "object.png",
                  "tools_3d.png", "case.gif")
"""Files that ``simulate`` writes into ``--out``."""


def _cmd_simulate(args: argparse.Namespace) -> int:
    from modelgen.experiments.case import DROP_DISTANCE_M, run_case, warning_lines, write_case
    from modelgen.files import OutputLock, Staging, check_out
    from modelgen.sim.loop import check_plant

    check_positive("--duration", args.duration, most=MAX_DURATION)
    check_positive("--stiffness", args.stiffness)
    check_positive("--width", args.width, most=MAX_WIDTH)
    check_positive("--width-estimate", args.width_estimate, most=MAX_WIDTH)
    check_positive("--force", args.force, strict=False)
    check_positive("--render-every", args.render_every, most=MAX_DURATION)
    check_positive("--release-at", args.release_at, strict=False, most=MAX_DURATION)
    check_seed(args.seed)
    check_config_file(args.config)
    check_plant(args.plant)  # before any note or warning
    traj = check_trajectory(args.trajectory, args.config)
    objects = user_objects(args.object_file)
    name = chosen_object(args.object, objects)
    resolve_object(name, objects)
    overrides = parse_pairs(args.set, "--set")
    params = parse_params(args.param, args.config)
    out = Path(args.out)
    renderer = None
    if args.render:
        if args.plant != "mujoco":
            raise NnvsicError("--render needs --plant mujoco")
    check_out(out, SIMULATE_FILES)
    warn_rest_pose(args.config)
    try:
        with OutputLock(out, "simulate"):
            with Staging(out) as stage:
                if args.render:
                    from modelgen.sim.plants.render import CaseRenderer

                    renderer = CaseRenderer(stage.path, every=args.render_every)
                choice = ScenarioChoice.from_flags(args, name=name, trajectory=traj,
                                                   overrides=overrides, objects=objects)
                res = run_case(choice.name, choice.trajectory, args.method, backend=args.backend,
                               config=args.config, params=params, engine=args.engine,
                               plant=args.plant, observer=renderer, **choice.keywords())
                if res.scenario.note:
                    print(f"nnvsic: note: {res.scenario.note}", file=sys.stderr)
                write_case(res, stage.path, plots=not args.no_plots)
                if renderer is not None:
                    renderer.finish()
                paths = stage.commit(last=("metrics.json",))
    except KeyboardInterrupt:
        print(f"nnvsic: interrupted: nothing written into {out}", file=sys.stderr)
        return 130
    m = res.metrics
    print(f"{res.scenario.label} / {trajectory_label(traj)} / {args.method} "
          f"({args.backend} backend, "
          f"{res.engine} loop, {args.plant} plant), "
          f"{res.scenario.duration:g} s simulated, f_d = {res.scenario.f_d:g} N")
    for key in _SUMMARY:
        v = m.get(key)
        shown = "not settled" if v is None and key == "settling_time_s" else (
            f"{v:.4g}" if isinstance(v, float) else str(v))
        print(f"  {key:<24} {shown}")
    for line in warning_lines(m):
        print(f"nnvsic: warning: {line}", file=sys.stderr)
    print(f"wrote {len(paths)} files into {out}")
    if m.get("dropped"):
        print(f"nnvsic: error: the grasp was lost at t = {m['dropped_at_s']:.3f} s (the object "
              f"more than {DROP_DISTANCE_M * 100:g} cm from the tools' midpoint while held): "
              f"its metrics, in {out / 'metrics.json'}, are not results", file=sys.stderr)
        return 1
    return 0


def _interrupted(out: Path) -> int:
    """One line after SIGINT: what is kept, how to go on; exit status 130."""
    from modelgen.experiments.store import CaseStore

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
    check_positive("--worker-timeout", args.worker_timeout, most=86400.0)
    check_seed(args.seed)


def _cmd_campaign(args: argparse.Namespace) -> int:
    from modelgen.config import load_config
    from modelgen.experiments.campaign import campaign_cases, run_campaign
    from modelgen.sim.loop import check_plant
    from modelgen.sim.scenarios import make_scenario

    check_positive("--duration", args.duration, most=MAX_DURATION)
    check_config_file(args.config)
    _check_jobs(args)
    check_plant(args.plant)  # before any note: a missing engine is the one line
    for spec in args.trajectories or ():
        check_trajectory(spec, args.config)  # a bad file is one line, before any note
    objects = user_objects(args.object_file)
    names = args.objects or (tuple(objects) if objects else tuple(OBJECTS))
    cfg = load_config(args.config)
    for name in dict.fromkeys(names):  # validates every name; one note per object
        note = make_scenario(name, objects=objects, scene=cfg.object,
                             scene_f_d=cfg.force.f_d).note
        if note:
            print(f"nnvsic: note: {name}: {note}", file=sys.stderr)
    cases = campaign_cases(objects=names, trajectories=args.trajectories or TRAJECTORIES,
                           methods=args.methods or None, variants=not args.no_variants)
    out = Path(args.out)
    try:
        run_campaign(out, backend=args.backend, config=args.config, duration=args.duration,
                     seed=args.seed, jobs=args.jobs, cases=cases,
                     overrides=parse_pairs(args.set, "--set"), progress=not args.quiet,
                     engine=args.engine, plant=args.plant, objects=objects,
                     scheduler=args.scheduler, resume=args.resume, seeds=args.seeds,
                     worker_timeout=args.worker_timeout)
    except KeyboardInterrupt:
        return _interrupted(out)
    print(f"{len(cases)} cases: wrote {out / 'table.md'}, {out / 'results.json'} and the plots")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from modelgen.experiments.sweep import make_settings, run_sweep, sweep_cases

    check_config_file(args.config)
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
                            resume=args.resume, progress=not args.quiet,
                            figures=not args.no_figures, worker_timeout=args.worker_timeout)
    except KeyboardInterrupt:
        return _interrupted(out)
    n = len(sweep_cases(settings))
    print(f"{n} cases ({len(settings.labels)} methods x {len(settings.stiffness)} stiffnesses "
          f"x {len(settings.width_errors)} width errors): wrote {out / 'sweep.csv'}"
          + ("" if args.no_figures else " and the heat maps"))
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
    s.add_argument("--object", metavar="NAME",
                   help=f"a preset of Table 1 ({', '.join(OBJECTS)}) or an object of "
                        "--object-file (required unless the file holds one object)")
    s.add_argument("--object-file", metavar="FILE",
                   help="TOML file of [objects.NAME] tables: your own objects")
    s.add_argument("--trajectory", required=True, metavar="T", help=TRAJECTORY_HELP)
    s.add_argument("--method", required=True, choices=METHODS)
    s.add_argument("--backend", default="c", choices=("c", "python"),
                   help="c: the compiled library (default); python: the reference")
    s.add_argument("--plant", default="analytic", choices=PLANTS,
                   help="analytic: our plant (default); mujoco: the MuJoCo physics engine")
    s.add_argument("--config", help="scene config (TOML); default: the 9-DOF scene")
    s.add_argument("--duration", type=float,
                   help="simulated time in s (default 90; a path file: 10 + its last t)")
    s.add_argument("--stiffness", type=float, help="true object stiffness k_e in N/m")
    s.add_argument("--width", type=float, help="true object width along the squeeze axis, m")
    s.add_argument("--width-estimate", type=float, help="width told to the controller, m")
    s.add_argument("--force", type=float, help="desired internal force f_d in N")
    s.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    s.add_argument("--draws", action="store_true",
                   help="also draw the F/T biases and the arms' calibration errors from "
                        "--seed (what the campaign's seeds vary; docs/simulation.md)")
    s.add_argument("--release-at", type=float, metavar="S",
                   help="command RELEASE at S s (the squeeze ramps down, the tools back off, "
                        "the controller returns to idle); default: hold to the end")
    s.add_argument("--set", action="append", metavar="FIELD=VALUE",
                   help="an object file's field (friction=0.4) or any scenario field by dotted "
                        "name (plant.servo.tau=0.03); repeatable (docs/simulation.md)")
    s.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="a controller parameter by its scene TOML name, e.g. nnvsic.B=5000 "
                        "(repeatable; docs/params.md)")
    s.add_argument("--engine", default="auto", choices=ENGINES, help=_ENGINE_HELP)
    s.add_argument("--no-plots", action="store_true", help="skip the PNG files")
    s.add_argument("--render", action="store_true",
                   help="with --plant mujoco: offscreen frames (frames/*.png) and case.gif")
    s.add_argument("--render-every", type=float, default=0.5, metavar="S",
                   help="simulated time between two rendered frames (default 0.5 s)")
    s.add_argument("--out", required=True, help="output folder")
    s.set_defaults(func=_cmd_simulate)

    c = sub.add_parser("campaign", help="4 methods x 4 objects x 2 trajectories: Tables 3-4")
    c.add_argument("--out", required=True, help="output folder")
    c.add_argument("--backend", default="c", choices=("c", "python"))
    c.add_argument("--plant", default="analytic", choices=PLANTS,
                   help="analytic: our plant (default); mujoco: the MuJoCo physics engine")
    c.add_argument("--config", help="scene config (TOML); default: the 9-DOF scene")
    c.add_argument("--duration", type=float, help="simulated time per case in s (default 90)")
    c.add_argument("--jobs", type=int, default=2,
                   help="local Dask worker processes (default 2; 1: in this process)")
    c.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    c.add_argument("--seeds", type=int, default=None, metavar="N",
                   help="run each case with the seeds SEED .. SEED+N-1, each drawing its own "
                        "sensor noise, F/T biases and arm calibration; the tables give mean "
                        "± sd (default: one run per case, the plant's fixed biases)")
    c.add_argument("--objects", nargs="+", metavar="NAME",
                   help=f"subset of objects: presets ({', '.join(OBJECTS)}) or objects of "
                        "--object-file (default: the file's objects, else the presets)")
    c.add_argument("--object-file", metavar="FILE",
                   help="TOML file of [objects.NAME] tables: your own objects (no paper "
                        "columns in the table)")
    c.add_argument("--trajectories", nargs="+", metavar="T",
                   help="subset of circle, rectangle, and/or path files (default: circle "
                        "rectangle)")
    c.add_argument("--methods", nargs="+", choices=ROW_LABELS, metavar="LABEL",
                   help="subset of the table's rows: cic, vdic, vsic, nnvsic, and the "
                        "ablations nnvsic-frozen, nnvsic-trained, cic-matched, nnvsic-paper "
                        "(default: all eight)")
    c.add_argument("--no-variants", action="store_true",
                   help="skip the printed-law variants of the baselines (vsic-printed, "
                        "vdic-nohold)")
    c.add_argument("--set", action="append", metavar="FIELD=VALUE",
                   help="an object file's field or a scenario field by dotted name, for every "
                        "case (repeatable)")
    c.add_argument("--engine", default="auto", choices=ENGINES, help=_ENGINE_HELP)
    c.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster (e.g. tcp://host:8786)")
    c.add_argument("--worker-timeout", type=float, default=60.0, metavar="S",
                   help="with --scheduler: stop (exit 1, cases kept for --resume) after S "
                        "seconds without a live worker (default 60)")
    c.add_argument("--resume", action="store_true",
                   help="finish an interrupted run in --out: rerun only missing or invalid cases")
    c.add_argument("--quiet", action="store_true", help="no progress bar")
    c.set_defaults(func=_cmd_campaign)

    from modelgen.experiments.ablations import LABELS
    from modelgen.experiments.sweep import DEFAULT_STIFFNESS, DEFAULT_WIDTH_ERROR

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
                   help="circle (default), rectangle, or a path file (CSV with the header "
                        "t,x,y,z,roll,pitch,yaw)")
    w.add_argument("--jobs", type=int, default=2,
                   help="local Dask worker processes (default 2; 1: in this process)")
    w.add_argument("--plant", default="analytic", metavar="P",
                   help="plant model (default: analytic)")
    w.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster (e.g. tcp://host:8786)")
    w.add_argument("--worker-timeout", type=float, default=60.0, metavar="S",
                   help="with --scheduler: stop (exit 1, cases kept for --resume) after S "
                        "seconds without a live worker (default 60)")
    w.add_argument("--resume", action="store_true",
                   help="finish an interrupted run in --out: rerun only missing or invalid cases")
    w.add_argument("--backend", default="c", choices=("c", "python"))
    w.add_argument("--config", help="scene config (TOML); default: the 9-DOF scene")
    w.add_argument("--duration", type=float, help="simulated time per case in s (default 90)")
    w.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    w.add_argument("--no-figures", action="store_true",
                   help="write sweep.csv only (the figures are most of a small sweep's time)")
    w.add_argument("--quiet", action="store_true", help="no progress bar")
    w.set_defaults(func=_cmd_sweep)


if __name__ == "__main__":  # pragma: no cover
    sys.exit("use: nnvsic simulate|campaign|sweep")
