"""The ``nnvsic`` command line: generate, poses, simulate, campaign, bench."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from modelgen.errors import NnvsicError


def _cmd_generate(args: argparse.Namespace) -> int:
    from modelgen.config import load_config
    from modelgen.export.generate import REPO_ROOT, diff_tree, render_tree, write_tree

    cfg = load_config(args.config)
    files = render_tree(cfg, methods=args.methods)
    out = Path(args.out) if args.out else REPO_ROOT / "generated"
    if args.check:
        diff = diff_tree(files, out)
        if diff:
            sys.stdout.write(diff)
            raise NnvsicError(f"{out} is stale: run `make generate` and commit the result")
        print(f"{out}: up to date ({len(files)} files)")
        return 0
    for path in write_tree(files, out):
        print(f"wrote {path}")
    return 0


def _cmd_poses(args: argparse.Namespace) -> int:
    import numpy as np

    from modelgen.config import load_config
    from modelgen.reference.kinematics import ToolKinematics
    from modelgen.robots import build_scene
    from modelgen.runtime.compiled import CompiledModel

    cfg = load_config(args.config)
    arms = build_scene(cfg)
    lib = CompiledModel.load(args.lib)
    lib.check_digest(cfg)
    np.set_printoptions(precision=6, suppress=True)
    print(f"scene '{cfg.scene.name}' ({cfg.path.name}), compiled library {lib.path}")
    for k, arm in enumerate(arms, start=1):
        p, r, jac = lib.tool_pose(k, arm.q_rest)
        p_ref, r_ref, j_ref = ToolKinematics(arm)(arm.q_rest)
        err = max(np.abs(p - p_ref).max(), np.abs(r - r_ref).max(), np.abs(jac - j_ref).max())
        print(f"{arm.name}: {arm.n} joints of {arm.urdf_path.name}, q_rest = {arm.q_rest}")
        print(f"  tool point p = {p} m, approach axis z = {r[:, 2]}")
        print(f"  |C - Pinocchio| = {err:.2e} over p, R and J")
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    import importlib.util

    from modelgen.export.generate import REPO_ROOT

    path = REPO_ROOT / "bench" / "run.py"
    spec = importlib.util.spec_from_file_location("nnvsic_bench", path)
    if spec is None or spec.loader is None:
        raise NnvsicError(f"benchmark script not found: {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    argv = ["--rounds", str(args.rounds)] + (["--no-scaling"] if args.no_scaling else []) + (
        ["--no-peer"] if args.no_peer else [])
    return int(module.main(argv))


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every ``nnvsic`` subcommand."""
    ap = argparse.ArgumentParser(prog="nnvsic", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)

    g = sub.add_parser("generate", help="emit the generated C tree (default: generated/)")
    g.add_argument("--config", help="scene config (TOML); default: the 9-DOF scene")
    g.add_argument("--out", help="output folder (default: generated/ of the repository)")
    g.add_argument("--check", action="store_true",
                   help="do not write: fail with a diff when the folder differs")
    g.add_argument("--methods", default=None, metavar="LIST",
                   help="comma-separated methods whose laws the build holds (cic, vdic, vsic, "
                        "nnvsic; default: all four)")
    g.set_defaults(func=_cmd_generate)

    p = sub.add_parser("poses", help="tool poses at the rest posture, compiled C vs Pinocchio")
    p.add_argument("--config", help="scene config (TOML); default: the 9-DOF scene")
    p.add_argument("--lib", help="compiled libnnvsic.so (default: build/libnnvsic.so)")
    p.set_defaults(func=_cmd_poses)

    from modelgen.sim.cli import add_sim_commands

    add_sim_commands(sub)  # simulate, campaign

    b = sub.add_parser("bench", help="benchmarks: ns per call, instructions, memory, scaling")
    b.add_argument("--rounds", type=int, default=7, help="interleaved rounds (default 7)")
    b.add_argument("--no-scaling", action="store_true", help="skip the scaling table")
    b.add_argument("--no-peer", action="store_true",
                   help="skip the fair-peer table (Pinocchio built at -O2 and -O3 -march=native)")
    b.set_defaults(func=_cmd_bench)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; a user's mistake prints one line on stderr and returns 2."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except NnvsicError as exc:
        print(f"nnvsic: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
