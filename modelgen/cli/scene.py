"""The ``nnvsic rest-pose`` and ``nnvsic check`` subcommands (arguments and actions)."""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
from pathlib import Path
from typing import Any

from modelgen.config import SceneConfig, load_config, parse_config
from modelgen.errors import NnvsicError
from modelgen.robots import ArmModel, build_scene
from modelgen.scene.targets import STANDOFF
from modelgen.sim.trajectories import TRAJECTORIES, UserPath, scene_path, trajectory_label

__all__ = ["add_check_arguments", "add_rest_pose_arguments", "check_command",
           "rest_pose_command"]


def _nonneg(name: str, value: float | None) -> None:
    if value is not None and (not math.isfinite(value) or value < 0.0):
        raise NnvsicError(f"{name} must be >= 0, got {value:g}")


def _object_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--object", metavar="NAME",
                   help="the object whose pushes and squeeze depth the path takes: a preset "
                        "(balloon, sponge, cardboard, plastic) or an object of --object-file "
                        "(default: the hard objects' pushes, 2 cm squeeze depth)")
    p.add_argument("--object-file", metavar="FILE", help="TOML file of [objects.NAME] tables")


def add_rest_pose_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``nnvsic rest-pose``."""
    p.add_argument("--config", required=True, metavar="IN",
                   help="scene config (TOML); q_rest may be left out")
    p.add_argument("--out", required=True, metavar="OUT",
                   help="the config written with q_rest (and the grasp yaw) filled in")
    p.add_argument("--standoff", type=float, default=STANDOFF, metavar="M",
                   help=f"approach pose: distance outside the estimated surface along the "
                        f"grasp normal, m (default {STANDOFF:g})")
    p.add_argument("--keep-yaw", action="store_true",
                   help="keep grasp1_rpy and grasp2_rpy (no search of the tool yaw)")
    p.add_argument("--no-path", action="store_true",
                   help="choose by the rest posture alone, not by the whole path")
    p.add_argument("--seed", type=int, default=0, help="seed of the random starts")
    p.add_argument("--trajectory", metavar="T",
                   help="choose by this path only: circle, rectangle or a path file (CSV "
                        "with the header t,x,y,z,roll,pitch,yaw; default: circle and "
                        "rectangle)")
    _object_arguments(p)


def add_check_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``nnvsic check``."""
    from modelgen.scene.check import CheckSettings

    d = CheckSettings()
    p.add_argument("--config", required=True, metavar="FILE", help="scene config (TOML)")
    p.add_argument("--trajectory", metavar="T",
                   help="check this path only: circle, rectangle or a path file (CSV with the "
                        "header t,x,y,z,roll,pitch,yaw; default: circle and rectangle)")
    p.add_argument("--min-margin", type=float, default=d.min_margin, metavar="RAD",
                   help=f"smallest joint-limit margin, rad|m (default {d.min_margin:g})")
    p.add_argument("--min-sigma", type=float, default=d.min_sigma, metavar="S",
                   help=f"smallest singular value of J (default {d.min_sigma:g})")
    p.add_argument("--min-clearance", type=float, default=d.min_clearance, metavar="M",
                   help=f"smallest distance between the arms' skeletons, m (default "
                        f"{d.min_clearance:g})")
    p.add_argument("--inset", type=float, metavar="M",
                   help="squeeze depth inside the estimated surface, m (default: from the "
                        "object, else 0.02)")
    _object_arguments(p)


def _scenario(args: argparse.Namespace, cfg: SceneConfig, *, scene_width: bool = False
              ) -> Any:
    """The scenario of ``--object`` (None without one).

    ``scene_width`` keeps the scene's width estimate (rest-pose solves ``q_rest`` for the
    scene it writes); otherwise the estimate is what ``simulate`` would tell the controller.
    """
    from modelgen.cli.args import chosen_object, user_objects
    from modelgen.sim.scenarios import make_scenario

    objects = user_objects(args.object_file)
    if args.object is None and not objects:
        return None
    name = chosen_object(args.object, objects)
    return make_scenario(name, objects=objects, pose0=tuple(cfg.object.pose0),
                         scene=cfg.object, scene_f_d=cfg.force.f_d,
                         width_estimate=cfg.object.width_estimate if scene_width else None)


def _rel_urdf_edits(text_cfg: SceneConfig, out: Path) -> dict[tuple[str, str], str]:
    """New ``urdf`` values for file paths that are relative to the input's folder."""
    edits: dict[tuple[str, str], str] = {}
    src, dst = text_cfg.path.parent, out.resolve().parent
    if src == dst:
        return edits
    for k, (sec, path) in enumerate(zip(text_cfg.arms, text_cfg.urdf_paths, strict=True),
                                    start=1):
        spec = sec.urdf
        if spec.startswith(("package:", "example-robot-data:")) or Path(spec).is_absolute():
            continue
        rel = os.path.relpath(path, dst)
        edits[(f"arm{k}", "urdf")] = '"' + rel.replace("\\", "/") + '"'
    return edits


def rest_pose_command(args: argparse.Namespace) -> int:
    """``nnvsic rest-pose``: solve, print the margins, write OUT (module docstring)."""
    from modelgen.scene.check import inset_of
    from modelgen.scene.rest_pose import rest_pose_text, solve_rest_poses
    from modelgen.scene.toml_edit import set_values
    from modelgen.sim.scenarios import HARD_PUSHES

    _nonneg("--standoff", args.standoff)
    if not 0 <= args.seed <= 2**63 - 1:
        raise NnvsicError(f"--seed must be >= 0 and <= {2**63 - 1}, got {args.seed}")
    src = Path(args.config)
    cfg = load_config(src)
    text = cfg.path.read_text(encoding="utf-8")
    arms = build_scene(cfg, require_rest=False)
    scen = _scenario(args, cfg, scene_width=True)
    out = Path(args.out)
    if not out.resolve().parent.is_dir():
        raise NnvsicError(f"--out: folder not found: {out.resolve().parent}")
    if out.is_dir():
        raise NnvsicError(f"--out {out} is a folder; name the config file to write")
    if not os.access(out.resolve().parent, os.W_OK | os.X_OK):
        raise NnvsicError(f"--out {out}: {out.resolve().parent} is read-only")
    pushes = scen.plant.pushes if scen is not None else HARD_PUSHES
    inset = inset_of(scen)
    kinds = _trajectories(args, cfg)
    names = ", ".join(trajectory_label(k) for k in kinds)
    poses = solve_rest_poses(cfg, arms, standoff=args.standoff, keep_yaw=args.keep_yaw,
                             path=not args.no_path, pushes=pushes, inset=inset,
                             seed=args.seed, trajectories=kinds)
    if not args.no_path:
        peak = max((abs(p.force) for p in pushes), default=0.0)
        print(f"paths: {names}, pushes up to {peak:g} N, squeezed "
              f"{100 * inset:.1f} cm inside the estimated surface")
    new_text = rest_pose_text(text, cfg, poses, keep_yaw=args.keep_yaw)
    urdf_edits = _rel_urdf_edits(cfg, out)
    if urdf_edits:
        new_text = set_values(new_text, urdf_edits, cfg.path.name)
    # The result must load as a whole scene before anything is written.
    new_cfg = parse_config(new_text, out.resolve())
    build_scene(new_cfg)
    for k, (arm, rp) in enumerate(zip(arms, poses, strict=True), start=1):
        unit = "m" if arm.joints[rp.worst_joint].kind == "prismatic" else "rad"
        print(f"{arm.name}: {arm.n} joints, q in Pinocchio's depth-first order: "
              f"{', '.join(arm.joint_names)}")
        print("  q_rest = [" + ", ".join(f"{x:.6f}" for x in rp.q) + "]")
        if not args.keep_yaw:
            print(f"  tool turned {rp.yaw:+.4f} rad about the grasp normal: grasp{k}_rpy = "
                  "[" + ", ".join(f"{x:.6f}" for x in rp.grasp_rpy) + "]")
        print(f"  at rest: smallest joint-limit margin {rp.margin:.3f} {unit} "
              f"({arm.joints[rp.worst_joint].name}), sigma_min(J) {rp.sigma_min:.3f}; "
              f"{rp.starts} starts reached the approach pose")
        if rp.path_score is not None:
            state = ("every grasp pose reached" if rp.path_missed == 0
                     else f"{rp.path_missed} grasp poses missed")
            print(f"  along {names} (squeezed): smallest margin "
                  f"{rp.path_margin:.3f}, sigma_min(J) {rp.path_sigma:.3f}, {state}")
            if rp.path_missed:
                print(f"nnvsic: warning: [{arm.name}] no posture found keeps every grasp pose "
                      "of the path in reach; `nnvsic check` lists where", file=sys.stderr)
    from modelgen.files import atomic_write_text

    try:  # a temporary file in the same folder, renamed: OUT is whole or untouched
        atomic_write_text(out, new_text)
    except OSError as exc:
        raise NnvsicError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc
    print(f"wrote {out}")
    return 0


def _trajectories(args: argparse.Namespace, cfg: SceneConfig) -> tuple[str | UserPath, ...]:
    """``--trajectory`` (a path file loaded and checked), or both paper trajectories.

    A path file is checked against the scene's command limits.
    """
    if args.trajectory is None:
        return TRAJECTORIES
    return (scene_path(args.trajectory, cfg.safety),)


def _with_rest(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel], scen: Any,
               kinds: tuple[str | UserPath, ...] = TRAJECTORIES
               ) -> tuple[SceneConfig, tuple[ArmModel, ArmModel], bool]:
    """The scene with the rest postures of ``nnvsic rest-pose`` when the config has none."""
    if all(sec.q_rest for sec in cfg.arms):
        return cfg, arms, False
    from modelgen.scene.check import inset_of
    from modelgen.scene.rest_pose import solve_rest_poses
    from modelgen.sim.scenarios import HARD_PUSHES

    pushes = scen.plant.pushes if scen is not None else HARD_PUSHES
    poses = solve_rest_poses(cfg, arms, pushes=pushes, inset=inset_of(scen), trajectories=kinds)
    obj = dataclasses.replace(cfg.object, grasp1_rpy=poses[0].grasp_rpy,
                              grasp2_rpy=poses[1].grasp_rpy)
    for arm, rp in zip(arms, poses, strict=True):
        arm.q_rest = rp.q
    return dataclasses.replace(cfg, object=obj), arms, True


def check_command(args: argparse.Namespace) -> int:
    """``nnvsic check``: the report on stdout, one line per problem on stderr; 0, 1 or 2."""
    from modelgen.scene.check import CheckSettings, check_scene, inset_of
    from modelgen.sim.scenarios import HARD_PUSHES

    for name in ("min_margin", "min_sigma", "min_clearance", "inset"):
        _nonneg("--" + name.replace("_", "-"), getattr(args, name))
    cfg = load_config(args.config)
    arms = build_scene(cfg, require_rest=False)
    scen = _scenario(args, cfg)
    if scen is not None and scen.width_estimate != cfg.object.width_estimate:
        cfg = dataclasses.replace(cfg, object=dataclasses.replace(
            cfg.object, width_estimate=scen.width_estimate))
    kinds = _trajectories(args, cfg)
    cfg, arms, solved = _with_rest(cfg, arms, scen, kinds)
    if solved:
        print("q_rest not given: checking the rest postures that `nnvsic rest-pose` solves")
    st = CheckSettings(min_margin=args.min_margin, min_sigma=args.min_sigma,
                       min_clearance=args.min_clearance)
    rep = check_scene(cfg, arms,
                      trajectories=kinds,
                      pushes=scen.plant.pushes if scen is not None else HARD_PUSHES,
                      inset=args.inset if args.inset is not None else inset_of(scen),
                      settings=st)
    for line in rep.lines:
        print(line)
    for line in rep.problems:
        print(f"nnvsic: check: {line}", file=sys.stderr)
    return 0 if rep.feasible else 1
