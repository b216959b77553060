"""The ``nnvsic`` command line's parser and entry point, and the model commands.

``generate``, ``export``, ``poses`` and ``bench`` are here; the simulator's commands are
:mod:`modelgen.cli.sim`, the scene tools' :mod:`modelgen.cli.scene`.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shlex
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import NoReturn

from modelgen.errors import NnvsicError


def _repo_generated() -> Path | None:
    """``generated/`` of the checkout; None for an installed package."""
    from modelgen.resources import checkout_root

    root = checkout_root()
    return None if root is None else root / "generated"


def _writing(out: Path, what: str) -> contextlib.AbstractContextManager[object]:
    """The lock of ``--out`` (:class:`modelgen.files.OutputLock`) for a command's writes.

    A second nnvsic run that writes into the same folder meanwhile is refused with one line;
    an OSError while writing becomes one line too.
    """
    from modelgen.files import OutputLock

    @contextlib.contextmanager
    def guarded() -> Iterator[object]:
        with OutputLock(out, what) as lock:
            try:
                yield lock
            except OSError as exc:
                raise NnvsicError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc

    return guarded()


def _cmd_generate(args: argparse.Namespace) -> int:
    from modelgen.cli.args import warn_rest_pose
    from modelgen.config import load_config
    from modelgen.export.artefacts import ARTEFACTS
    from modelgen.export.generate import diff_tree, generate_command, render_tree, write_tree
    from modelgen.files import check_out

    cfg = load_config(args.config)
    repo = _repo_generated()
    out = Path(args.out) if args.out else (repo or Path("generated"))
    if not args.check:
        check_out(out, [a.path for a in ARTEFACTS])
    in_repo = repo is not None and out.resolve() == repo.resolve()
    files = render_tree(cfg, methods=args.methods,
                        command=generate_command(cfg, default_out=in_repo,
                                                 methods=args.methods))
    warn_rest_pose(args.config)
    if args.check:
        if out.exists() and not out.is_dir():
            raise NnvsicError(f"--out {out} is a file, not a folder")
        diff = diff_tree(files, out)
        if diff:
            sys.stdout.write(diff)
            raise NnvsicError(f"{out} is stale: run `make generate` and commit the result")
        print(f"{out}: up to date ({len(files)} files)")
        return 0
    with _writing(out, "generate"):
        written = write_tree(files, out)
    for path in written:
        print(f"wrote {path}")
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from modelgen.config import load_config
    from modelgen.export.package import package_files, write_package

    methods = None
    if args.methods is not None:
        methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    from modelgen.files import check_out

    out = Path(args.out)
    check_out(out)
    cfg = load_config(args.config)
    files = package_files(cfg, prefix=args.prefix, methods=methods, precision=args.precision)
    with _writing(out, "export"):
        written = write_package(files, out)
    print(f"wrote {len(written)} files of the C package '{args.prefix}' ({args.precision}, "
          f"scene '{cfg.scene.name}') to {out}")
    src, build = shlex.quote(str(out)), shlex.quote(str(out / "build"))
    print(f"build: cmake -S {src} -B {build} && cmake --build {build} "
          f"&& cmake --install {build} --prefix PREFIX")
    return 0


def _cmd_poses(args: argparse.Namespace) -> int:
    import numpy as np

    from modelgen.binding import library_for
    from modelgen.binding.compiled import CompiledModel
    from modelgen.config import load_config
    from modelgen.reference.kinematics import ToolKinematics
    from modelgen.robots import build_scene

    cfg = load_config(args.config)
    arms = build_scene(cfg)
    chosen = args.lib or os.environ.get("NNVSIC_LIB")
    if chosen:
        flag = "--lib" if args.lib else "$NNVSIC_LIB"
        path = Path(chosen)
        if not path.is_file():
            raise NnvsicError(f"{flag} {chosen}: no such file (build one with `make build`)")
        try:
            lib = CompiledModel.load(str(path.resolve()))
        except (OSError, AttributeError) as exc:
            first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
            raise NnvsicError(f"{flag} {chosen} is not a libnnvsic.so built by nnvsic "
                              f"({first})") from exc
        if lib.digest != cfg.digest:
            raise NnvsicError(f"{lib.path} was generated from another scene than "
                              f"{cfg.path.name}; leave out --lib and `nnvsic poses` builds "
                              "the scene's own library")
    else:  # the scene's library, generated and built when needed (as Controller.from_config)
        lib = CompiledModel(library_for(cfg))
    np.set_printoptions(precision=6, suppress=True)
    print(f"scene '{cfg.scene.name}' ({cfg.path.name}), compiled library {lib.path}")
    for k, arm in enumerate(arms, start=1):
        p, r, jac = lib.tool_pose(k, arm.q_rest)
        p_ref, r_ref, j_ref = ToolKinematics(arm)(arm.q_rest)
        err = max(np.abs(p - p_ref).max(), np.abs(r - r_ref).max(), np.abs(jac - j_ref).max())
        print(f"{arm.name}: {arm.n} joints of {arm.urdf_path.name}, q in Pinocchio's "
              f"depth-first order: {', '.join(arm.joint_names)}")
        print(f"  q_rest = {arm.q_rest}")
        print(f"  tool point p = {p} m, approach axis z = {r[:, 2]}")
        print(f"  |C - Pinocchio| = {err:.2e} over p, R and J")
    return 0


def _cmd_rest_pose(args: argparse.Namespace) -> int:
    from modelgen.cli.scene import rest_pose_command

    return rest_pose_command(args)


def _cmd_check(args: argparse.Namespace) -> int:
    from modelgen.cli.scene import check_command

    return check_command(args)


def _cmd_bench(args: argparse.Namespace) -> int:
    import importlib.util

    from modelgen.resources import checkout_path

    path = checkout_path("bench", "run.py", what="nnvsic bench")
    spec = importlib.util.spec_from_file_location("nnvsic_bench", path)
    if spec is None or spec.loader is None:
        raise NnvsicError(f"benchmark script not found: {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    argv = ["--rounds", str(args.rounds)] + (["--no-scaling"] if args.no_scaling else []) + (
        ["--no-peer"] if args.no_peer else [])
    return int(module.main(argv))


def _int_in(lo: int, hi: int) -> Callable[[str], int]:
    """An argparse type: a whole number from ``lo`` to ``hi``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"must be from {lo} to {hi}, got {value}")
        return value

    return parse


class _Parser(argparse.ArgumentParser):
    """argparse with a user's mistake on one line: ``nnvsic: error: ...`` and exit 2."""

    def error(self, message: str) -> NoReturn:
        """Print one line (no usage block) and exit with status 2."""
        cmd = self.prog.removeprefix("nnvsic").strip()
        where = f"{cmd}: " if cmd else ""
        self.exit(2, f"nnvsic: error: {where}{one_line(message)} (see `{self.prog} --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every ``nnvsic`` subcommand."""
    import modelgen

    ap = _Parser(prog="nnvsic", description=__doc__)
    ap.add_argument("--version", action="version", version=f"nnvsic {modelgen.__version__}")
    sub = ap.add_subparsers(dest="command", required=True)

    g = sub.add_parser("generate", help="emit the generated C tree (default: generated/)")
    g.add_argument("--config", metavar="FILE",
                   help="scene config (TOML); default: the 9-DOF scene")
    g.add_argument("--out", metavar="DIR", help="output folder (default: generated/ of the "
                   "repository; ./generated for an installed package)")
    g.add_argument("--check", action="store_true",
                   help="do not write: fail with a diff when the folder differs")
    g.add_argument("--methods", default=None, metavar="LIST",
                   help="comma-separated methods whose laws the build holds (cic, vdic, vsic, "
                        "nnvsic; default: all four)")
    g.set_defaults(func=_cmd_generate)

    e = sub.add_parser("export", help="write a self-contained C package (CMake, make, "
                       "pkg-config) of one scene")
    e.add_argument("--config", metavar="FILE",
                   help="scene config (TOML); default: the 9-DOF scene")
    e.add_argument("--out", metavar="DIR", required=True, help="package folder (created; "
                   "files of an earlier export there are replaced)")
    e.add_argument("--prefix", metavar="NAME", default="nnvsic", help="prefix of every C "
                   "symbol, type, macro and file (default nnvsic)")
    e.add_argument("--methods", metavar="LIST", help="comma-separated cycles to build, of "
                   "cic,vdic,vsic,nnvsic (default: all)")
    e.add_argument("--precision", choices=("double", "float32"), default="double",
                   help="real type of the library and its API (default double)")
    e.set_defaults(func=_cmd_export)

    p = sub.add_parser("poses", help="tool poses at the rest posture, compiled C vs Pinocchio")
    p.add_argument("--config", metavar="FILE",
                   help="scene config (TOML); default: the 9-DOF scene")
    p.add_argument("--lib", metavar="FILE", help="compiled libnnvsic.so (default: "
                   "$NNVSIC_LIB, else build/libnnvsic.so of the checkout, else built for the "
                   "scene)")
    p.set_defaults(func=_cmd_poses)

    from modelgen.cli.scene import add_check_arguments, add_rest_pose_arguments

    r = sub.add_parser("rest-pose", help="solve q_rest of both arms at their approach poses")
    add_rest_pose_arguments(r)
    r.set_defaults(func=_cmd_rest_pose)

    c = sub.add_parser("check", help="whole-path feasibility: reach, joint margins, "
                                     "singularities, clearance (exit 0 ok, 1 not, 2 bad input)")
    add_check_arguments(c)
    c.set_defaults(func=_cmd_check)

    from modelgen.cli.sim import add_sim_commands

    add_sim_commands(sub)  # simulate, campaign, sweep

    b = sub.add_parser("bench", help="benchmarks: ns per call, instructions, memory, scaling")
    b.add_argument("--rounds", type=_int_in(1, 1000), default=7,
                   help="interleaved rounds, 1 to 1000 (default 7)")
    b.add_argument("--no-scaling", action="store_true", help="skip the scaling table")
    b.add_argument("--no-peer", action="store_true",
                   help="skip the fair-peer table (Pinocchio built at -O2 and -O3 -march=native)")
    b.set_defaults(func=_cmd_bench)
    return ap


def _usage_groups(line: str) -> list[str]:
    """Split a one-line usage into its arguments: ``[--a X]``, ``--b {x,y}``, ``--c D``."""
    parts: list[str] = []
    depth = 0
    word = ""
    for ch in line + " ":
        depth += ch in "[{("
        depth -= ch in "]})"
        if ch == " " and depth == 0:
            if word:
                parts.append(word)
            word = ""
        else:
            word += ch
    groups: list[str] = []
    for part in parts:
        if groups and groups[-1].startswith("-") and " " not in groups[-1] and \
                not part.startswith(("-", "[")):
            groups[-1] += " " + part  # a required option and its value
        else:
            groups.append(part)
    return groups


def synopsis(width: int = 96) -> str:
    """One usage per subcommand, from the parsers: README's synopsis (``make docs``).

    Each usage is argparse's, without ``[-h]``, wrapped at ``width`` columns between arguments
    with shell line continuations; the subcommands come in the parser's order.
    """
    parser = build_parser()
    actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    lines: list[str] = []
    for name, sub in actions[0].choices.items():
        sub.formatter_class = lambda prog: argparse.HelpFormatter(prog, width=100_000)
        usage = " ".join(sub.format_usage().removeprefix("usage:").split())
        groups = [g for g in _usage_groups(usage) if g != "[-h]"]
        if groups[:2] != ["nnvsic", name]:
            raise ValueError(f"unexpected usage of {name}: {usage}")
        line = f"nnvsic {name}"
        for group in groups[2:]:
            if len(line) + 1 + len(group) + 2 > width:
                lines.append(line + " \\")
                line = "    " + group
            else:
                line += " " + group
        lines.append(line)
    return "\n".join(lines) + "\n"


def one_line(message: str) -> str:
    """``message`` on one line: a line break or another control character is shown escaped.

    The last guard of the one-line promise, for a message that quotes a user's text (a path,
    a compiler's output) unescaped.
    """
    if message.isprintable():
        return message
    return "".join(ch if ch.isprintable() else ascii(ch)[1:-1] for ch in message.strip())


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; a user's mistake prints one line on stderr and returns 2.

    An infeasible scene (:class:`modelgen.errors.InfeasibleError`) returns 1. SIGINT prints
    one line and returns 130 (a campaign or sweep says what it kept). Run as the command
    (``argv`` None), an interrupted process that used Dask then ends at once: the
    interpreter's teardown of the Dask modules alone takes about a second.
    """
    try:
        args = build_parser().parse_args(argv)
        rc = int(args.func(args))
        # a reader that went away shows at the flush of a buffered pipe: here, inside the
        # handler below, and not in the interpreter's exit (exit status 120)
        sys.stdout.flush()
    except NnvsicError as exc:
        print(f"nnvsic: error: {one_line(str(exc))}", file=sys.stderr)
        return int(getattr(exc, "exit_code", 2))
    except KeyboardInterrupt:
        print("nnvsic: interrupted", file=sys.stderr)
        rc = 130
    except BrokenPipeError:  # stdout closed early (`nnvsic sweep ... | head -1`): not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    if rc == 130 and argv is None and "distributed" in sys.modules:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)  # every file is closed and renamed, the workers are gone
    return rc


if __name__ == "__main__":
    sys.exit(main())
