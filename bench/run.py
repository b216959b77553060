"""Benchmarks of the compiled controller against its peers, measured side by side in one run.

``make bench`` (or ``nnvsic bench``) prints five tables and the goals:

1. ns per call, median and min-max over interleaved rounds (each round the fastest of
   :data:`BATCHES` batches), with ratios: the full firmware call
   ``nnvsic_step`` per method (one FK per arm, shared by the wrench conversion, the stages and
   the limits) and the cycle alone (``nnvsic_cycle_eval``: FK and stages), for the default
   9-DOF scene and the Panda scene; the compiled FK + Jacobian of one arm against Pinocchio's
   C++ on the same arm (its fastest documented path, :data:`PIN_PATHS`); the Python reference
   cycle; the CasADi ``Function`` of the whole cycle called from Python.
2. instructions per call counted by ``valgrind --tool=callgrind`` (deterministic), for code
   built with ``-O2 -march=x86-64-v3``;
3. memory: bytes of ctx, params and work, and heap allocations per cycle (valgrind memcheck);
4. scaling of ``nnvsic_step`` (NNVSIC) with the arms' degrees of freedom and with the WNN size,
   ns and instructions (also a PNG);
5. the fair peer: our FK + J against each documented Pinocchio path, both sides built with the
   same flags, at ``-O2`` and at ``-O3 -march=native``; time and instruction ratios.
6. the plants' cost per control period and per 90 s case, analytic beside MuJoCo
   (``bench/mujoco_cost.py``);
7. the cost of whole cases, compiled loop beside the Python loop, against case length and
   number of cases (``bench/sim_cost.py``).

Results also go to ``build/bench/results.json``; the plot to ``build/bench/scaling.png``.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from modelgen.binding import library_for  # noqa: E402
from modelgen.config import DATA_DIR, SceneConfig, load_config, parse_config  # noqa: E402
from modelgen.cycle_layout import METHODS, default_params, initial_state  # noqa: E402
from modelgen.reference.cycle import ReferenceCycle  # noqa: E402
from modelgen.robots import ArmModel, build_scene  # noqa: E402
from modelgen.symbolic.cycle import build_cycle_function  # noqa: E402

OUT = ROOT / "build" / "bench"
CMEEL = Path(np.__file__).resolve().parents[1] / "cmeel.prefix"
PIN_DEFINES = ["-DNDEBUG", "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
               "-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30"]
"""Without ``PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION``: Pinocchio's algorithms are instantiated
in bench/pin_bench.cpp and compiled with its flags, not taken from the wheel's library."""
PIN_PATHS = ("fk-frame", "joint-jac", "frame-jac")
"""Pinocchio's documented ways to the tool pose and frame Jacobian (bench/pin_bench.cpp):
forwardKinematics + updateFramePlacement + computeFrameJacobian (the chain twice; the path
of earlier versions of this benchmark), computeJointJacobians + getFrameJacobian, and
computeFrameJacobian alone."""
FLAG_SETS = {"-O2": ["-O2"], "-O3 -march=native": ["-O3", "-march=native"]}
"""Flags of the fair-peer table, the same for both sides."""
COUNT_FLAGS = {"-O2": ["-O2"], "-O3 -march=native": ["-O3", "-march=x86-64-v3"]}
"""Flags of the builds callgrind counts: valgrind cannot run this machine's AVX-512, so the
native build is counted as -O3 -march=x86-64-v3 (AVX2, FMA)."""
BATCHES = "5"
"""Batches per C measurement (:func:`_batch_ns`)."""
STEP_GOAL_INSTR = 10_000
STEP_GOAL_NS = 1_200.0
"""Goals of the fused firmware step, NNVSIC, 9-DOF scene, -O2 (issue 11)."""


def _run(cmd: list[str]) -> str:
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def _batch_ns(cmd: list[str]) -> float:
    """Time per call (ns) of the fastest batch of a C benchmark run (``<batches> <calls>``).

    On a shared machine a batch that the scheduler interrupts gets slower, never faster, so
    the fastest of a few short batches estimates the cost of the code; the tables report the
    median of these over the interleaved rounds.
    """
    return min(float(line.split()[1]) for line in _run(cmd).splitlines())


def _tag(flags: list[str]) -> str:
    return "_".join(f.lstrip("-").replace("=", "-") for f in flags)


def compile_bench_c(gen_dir: Path, lib_dir: Path, exe: Path,
                    flags: list[str] | None = None) -> Path:
    """bench/bench_c.c against a generated tree.

    Linked with the tree's -O2 static library, or, with ``flags``, compiled together with
    every source of the library under those flags.
    """
    if exe.is_file() and exe.stat().st_mtime > (ROOT / "bench" / "bench_c.c").stat().st_mtime \
            and exe.stat().st_mtime > (lib_dir / "libnnvsic.a").stat().st_mtime:
        return exe
    exe.parent.mkdir(parents=True, exist_ok=True)
    if flags:
        srcs = sorted((ROOT / "runtime" / "src").glob("*.c"))
        mk = (gen_dir / "nnvsic_generated.mk").read_text()
        gen = re.search(r"NNVSIC_GENERATED_SRCS := (.*)", mk)
        assert gen is not None
        srcs += [gen_dir / s for s in gen.group(1).split()]
        cmd = ["cc", "-std=c99", *flags, "-Wno-unused-parameter",
               f"-I{ROOT / 'runtime' / 'include'}", f"-I{gen_dir}", str(ROOT / "bench/bench_c.c"),
               *map(str, srcs), "-lm", "-o", str(exe)]
    else:
        cmd = ["cc", "-std=c99", "-O2", f"-I{ROOT / 'runtime' / 'include'}", f"-I{gen_dir}",
               str(ROOT / "bench/bench_c.c"), str(lib_dir / "libnnvsic.a"), "-lm", "-o", str(exe)]
    subprocess.run(cmd, check=True)
    return exe


def compile_pin_bench(flags: list[str] | None = None) -> Path:
    """bench/pin_bench.cpp against the headers of the ``pin`` wheel, with ``flags`` (cached)."""
    flags = flags or ["-O2"]
    exe = OUT / f"pin_bench_{_tag(flags)}"
    src = ROOT / "bench" / "pin_bench.cpp"
    if exe.is_file() and exe.stat().st_mtime > src.stat().st_mtime:
        return exe
    OUT.mkdir(parents=True, exist_ok=True)
    print(f"compiling the Pinocchio C++ benchmark with {' '.join(flags)} (a minute or two, "
          "once)...", file=sys.stderr)
    subprocess.run(["g++", *flags, "-std=c++17", *PIN_DEFINES, f"-I{CMEEL / 'include'}",
                    f"-I{CMEEL / 'include' / 'eigen3'}", str(src), f"-L{CMEEL / 'lib'}",
                    "-lpinocchio_default", f"-Wl,-rpath,{CMEEL / 'lib'}", "-o", str(exe)],
                   check=True)
    return exe


def write_pin_model(arm: ArmModel, path: Path) -> None:
    """The arm's chain as bench/pin_bench.cpp reads it (placements and axes of our model)."""
    model = arm.model
    frame = model.frames[arm.tool_frame_id]
    info = {j.joint_id: j for j in arm.joints}
    lines = [str(len(arm.joints))]
    for jid in range(1, model.njoints):
        j = info[jid]
        m = model.jointPlacements[jid]
        kind = {"revolute": "R", "continuous": "U", "prismatic": "P"}[j.kind]
        aligned = {(1.0, 0.0, 0.0): "X", (0.0, 1.0, 0.0): "Y", (0.0, 0.0, 1.0): "Z"}
        kind += aligned.get(j.axis, "")  # the joint types that Pinocchio's URDF parser picks
        vals = [*m.rotation.reshape(-1).tolist(), *m.translation.tolist(), *j.axis]
        lines.append(f"{kind} {model.parents[jid]} " + " ".join(repr(float(v)) for v in vals))
    vals = [*frame.placement.rotation.reshape(-1).tolist(), *frame.placement.translation.tolist()]
    lines.append(f"{frame.parentJoint} " + " ".join(repr(float(v)) for v in vals))
    path.write_text("\n".join(lines) + "\n")


def callgrind_per_call(exe: Path, args: list[str], symbol: str, calls: int) -> float | None:
    """Instructions per call of ``symbol`` (inclusive), by callgrind; None without valgrind."""
    if shutil.which("valgrind") is None:
        return None
    out = OUT / "callgrind.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                    f"--toggle-collect={symbol}", str(exe), *args, "1", str(calls)],
                   check=True, capture_output=True)
    m = re.search(r"^summary:\s+(\d+)", out.read_text(), re.MULTILINE)
    return int(m.group(1)) / calls if m else None


def heap_allocs(exe: Path, args: list[str], calls: int) -> int | None:
    """Heap allocations of a run of ``calls`` cycles (valgrind memcheck's 'total heap usage')."""
    if shutil.which("valgrind") is None:
        return None
    proc = subprocess.run(["valgrind", str(exe), *args, "1", str(calls)], check=True,
                          capture_output=True, text=True)
    m = re.search(r"total heap usage: ([\d,]+) allocs", proc.stderr)
    return int(m.group(1).replace(",", "")) if m else None


class Scene:
    """A scene's config, arms, generated tree, library and benchmark executables."""

    def __init__(self, cfg: SceneConfig, tag: str) -> None:
        self.cfg = cfg
        self.tag = tag
        self.arms = build_scene(cfg)
        lib = library_for(cfg)
        self.lib_dir = lib.parent
        self.gen_dir = ROOT / "generated" if lib.parent == ROOT / "build" else \
            lib.parent.parent / "generated"
        self.exe = compile_bench_c(self.gen_dir, self.lib_dir, OUT / tag / "bench_c")

    def v3(self) -> Path:
        """The benchmark built with -O2 -march=x86-64-v3, for callgrind."""
        return self.built(["-O2", "-march=x86-64-v3"])

    def built(self, flags: list[str]) -> Path:
        """The benchmark with every source of the library compiled with ``flags``."""
        return compile_bench_c(self.gen_dir, self.lib_dir,
                               OUT / self.tag / f"bench_c_{_tag(flags)}", flags)


def _variant(text: str, name: str) -> SceneConfig:
    path = OUT / "configs" / f"{name}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return parse_config(text, path)


def _py_ns(fn: Callable[[int], object], calls: int) -> float:
    t0 = time.perf_counter_ns()
    for k in range(calls):
        fn(k)
    return (time.perf_counter_ns() - t0) / calls


def timing(default: Scene, panda: Scene, rounds: int) -> dict[str, list[float]]:
    """Table 1: every path, round after round (interleaved), ns per call."""
    pin_exe = compile_pin_bench(FLAG_SETS["-O2"])
    models = {}
    for scene in (default, panda):
        models[scene.tag] = OUT / scene.tag / "arm1.pinmodel"
        write_pin_model(scene.arms[0], models[scene.tag])
    cfg, arms = default.cfg, default.arms
    params, state = default_params(cfg, arms), initial_state(cfg, arms)
    rng = np.random.default_rng(0)
    qs = [(arms[0].random_q(rng), arms[1].random_q(rng)) for _ in range(64)]
    f1 = np.array([0.0, 20.0, 0, 0, 0, 0])
    xod, zero = np.array(cfg.object.pose0), np.zeros(6)
    ref = ReferenceCycle(cfg, arms, "nnvsic")
    cas = build_cycle_function(cfg, arms, "nnvsic")

    def args(k: int) -> tuple[np.ndarray, ...]:
        q1, q2 = qs[k % len(qs)]
        return (q1, q2, f1, -f1, xod, zero, zero, state, params)

    rows: dict[str, list[float]] = {}
    for _ in range(rounds):
        for scene in (default, panda):
            t = scene.tag
            for i, m in enumerate(METHODS):
                if t == "panda" and m != "nnvsic":
                    continue
                rows.setdefault(f"{t}: C nnvsic_step {m}", []).append(
                    _batch_ns([str(scene.exe), "step", str(i), BATCHES, "1000"]))
            rows.setdefault(f"{t}: C cycle alone nnvsic", []).append(
                _batch_ns([str(scene.exe), "cycle", "3", BATCHES, "1000"]))
            rows.setdefault(f"{t}: C FK + J arm 1", []).append(
                _batch_ns([str(scene.exe), "kin", BATCHES, "5000"]))
            for path in PIN_PATHS:
                rows.setdefault(f"{t}: Pinocchio C++ FK + J arm 1 [{path}]", []).append(
                    _batch_ns([str(pin_exe), str(models[t]), path, BATCHES, "5000"]))
        rows.setdefault("default: Python reference cycle nnvsic", []).append(
            _py_ns(lambda k: ref.step(*args(k)), 60))
        rows.setdefault("default: CasADi Function from Python nnvsic", []).append(
            _py_ns(lambda k: cas(*args(k)), 60))
    for t in (default.tag, panda.tag):  # the peer's row: its fastest path in this run
        fastest = min(PIN_PATHS, key=lambda path: statistics.median(
            rows[f"{t}: Pinocchio C++ FK + J arm 1 [{path}]"]))
        rows[f"{t}: Pinocchio C++ FK + J arm 1"] = rows[
            f"{t}: Pinocchio C++ FK + J arm 1 [{fastest}]"]
    return rows


def instructions(default: Scene, panda: Scene) -> dict[str, float | None]:
    """Table 2: callgrind instructions per call (x86-64-v3 build)."""
    out: dict[str, float | None] = {}
    for scene in (default, panda):
        exe = scene.v3()
        for i, m in enumerate(METHODS):
            out[f"{scene.tag}: nnvsic_step {m}"] = callgrind_per_call(
                exe, ["step", str(i)], "nnvsic_step", 200)
        out[f"{scene.tag}: cycle alone nnvsic"] = callgrind_per_call(
            exe, ["cycle", "3"], "nnvsic_cycle_eval", 200)
        out[f"{scene.tag}: FK + J arm 1"] = callgrind_per_call(
            exe, ["kin"], "nnvsic_kin_tool_pose", 1000)
    return out


def memory(default: Scene) -> dict[str, int | None]:
    """Table 3: bytes of the structs and work, heap allocations per cycle."""
    import ctypes

    from modelgen.binding.compiled import CompiledModel

    lib = CompiledModel(default.lib_dir / "libnnvsic.so").lib
    sizes = [ctypes.c_int32() for _ in range(4)]
    lib.nnvsic_struct_sizes(*(ctypes.byref(x) for x in sizes))
    header = (default.gen_dir / "nnvsic_model.h").read_text()
    macro = dict(re.findall(r"^#define (NNVSIC_SZ_\w+_MAX) (\d+)", header, re.M))
    work = 8 * int(macro["NNVSIC_SZ_W_MAX"]) + 4 * int(macro["NNVSIC_SZ_IW_MAX"])
    few, many = heap_allocs(default.exe, ["step", "3"], 10), heap_allocs(
        default.exe, ["step", "3"], 1010)
    return {"sizeof(nnvsic_ctx)": sizes[0].value, "sizeof(nnvsic_params)": sizes[1].value,
            "sizeof(nnvsic_input)": sizes[2].value, "sizeof(nnvsic_output)": sizes[3].value,
            "work of the generated code (in ctx)": work,
            "heap allocations in 1000 cycles": None if few is None or many is None
            else many - few}


def scaling(rounds: int) -> list[dict[str, object]]:
    """Table 4: the NNVSIC step against arm DOF and WNN size."""
    sys.path.insert(0, str(ROOT / "tests"))
    from tests.conftest import ZOO, zoo_config_text

    base = (DATA_DIR / "configs" / "default.toml").read_text()
    cases: list[tuple[str, str, SceneConfig]] = []
    for name in ("ur5", "xarm7", "arm9"):
        robot = next(r for r in ZOO if r.name == name)
        cases.append(("dof", name, _variant(zoo_config_text(robot), f"dof_{name}")))
    for n in (4, 8, 16, 32):
        text = base.replace("n_nodes = 8", f"n_nodes = {n}")
        cases.append(("wnn", f"n={n}", _variant(text, f"wnn_{n}")))
    out = []
    for kind, name, cfg in cases:
        scene = Scene(cfg, f"scaling_{kind}_{name.replace('=', '')}")
        ns = statistics.median(_batch_ns([str(scene.exe), "step", "3", BATCHES, "1000"])
                               for _ in range(rounds))
        instr = callgrind_per_call(scene.v3(), ["step", "3"], "nnvsic_step", 100)
        out.append({"kind": kind, "case": name, "dof": scene.arms[0].n,
                    "nodes": cfg.nnvsic.n_nodes, "ns": ns, "instructions": instr})
    return out


def fair_peer(default: Scene, rounds: int) -> list[dict[str, object]]:
    """Table 5: our FK + J of arm 1 against each Pinocchio path, same flags on both sides.

    For each flag set of :data:`FLAG_SETS` the C library sources and bench/pin_bench.cpp are
    built with those flags; the two run round after round (interleaved). Instructions come
    from the :data:`COUNT_FLAGS` builds: ``nnvsic_kin_tool_pose`` on our side,
    ``pin_tool_pose`` (one call of the path) on Pinocchio's.
    """
    model = OUT / default.tag / "arm1.pinmodel"
    write_pin_model(default.arms[0], model)
    out = []
    for label, flags in FLAG_SETS.items():
        ours, pin = default.built(flags), compile_pin_bench(flags)
        ours_count, pin_count = default.built(COUNT_FLAGS[label]), compile_pin_bench(
            COUNT_FLAGS[label])
        times: dict[str, list[float]] = {}
        for _ in range(rounds):
            times.setdefault("ours", []).append(_batch_ns([str(ours), "kin", BATCHES, "5000"]))
            for path in PIN_PATHS:
                times.setdefault(path, []).append(
                    _batch_ns([str(pin), str(model), path, BATCHES, "5000"]))
        ours_instr = callgrind_per_call(ours_count, ["kin"], "nnvsic_kin_tool_pose", 1000)
        ours_ns = statistics.median(times["ours"])
        for path in PIN_PATHS:
            pin_instr = callgrind_per_call(pin_count, [str(model), path], "pin_tool_pose", 1000)
            ns = statistics.median(times[path])
            out.append({"flags": label, "count_flags": " ".join(COUNT_FLAGS[label]),
                        "path": path, "ours_ns": ours_ns, "pin_ns": ns,
                        "time_ratio": ns / ours_ns, "ours_instr": ours_instr,
                        "pin_instr": pin_instr,
                        "instr_ratio": None if ours_instr is None or pin_instr is None
                        else pin_instr / ours_instr})
    return out


def plot_scaling(rows: list[dict[str, object]], path: Path) -> None:
    """Two panels: ns and instructions per NNVSIC step against DOF and against WNN nodes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, kind, key, label in ((axes[0], "dof", "dof", "degrees of freedom per arm"),
                                 (axes[1], "wnn", "nodes", "WNN nodes per arm")):
        sel = [r for r in rows if r["kind"] == kind]
        x = [float(r[key]) for r in sel]  # type: ignore[arg-type]
        ax.plot(x, [float(r["ns"]) for r in sel], "o-", label="ns per step")  # type: ignore
        ax.set_xlabel(label)
        ax.set_ylabel("ns per nnvsic_step (median)")
        ax.grid(alpha=0.3)
        if all(r["instructions"] is not None for r in sel):
            ax2 = ax.twinx()
            ax2.plot(x, [float(r["instructions"]) / 1000 for r in sel],  # type: ignore
                     "s--", color="tab:orange")
            ax2.set_ylabel("thousand instructions (callgrind)", color="tab:orange")
    fig.suptitle("Cost of the fused NNVSIC step (nnvsic_step, -O2; instructions at -O2 "
                 "-march=x86-64-v3)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _fmt(v: float | None, digits: int = 0) -> str:
    return "-" if v is None else f"{v:,.{digits}f}"


def _plant_cost(rounds: int) -> dict[str, object]:
    """The analytic and MuJoCo plants' cost per control period (bench/mujoco_cost.py)."""
    from modelgen.errors import NnvsicError

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import mujoco_cost

    try:
        return dict(mujoco_cost.report(rounds))
    except NnvsicError as exc:  # mujoco not installed
        print(f"\n(plant cost skipped: {exc})")
        return {}


def main(argv: list[str] | None = None) -> int:
    """Run every benchmark and print the tables."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7, help="interleaved rounds (default 7)")
    ap.add_argument("--no-scaling", action="store_true", help="skip table 4")
    ap.add_argument("--no-sim-cost", action="store_true", help="skip bench/sim_cost.py")
    ap.add_argument("--no-peer", action="store_true",
                    help="skip table 5 (it compiles Pinocchio with -O3 -march=native once)")
    args = ap.parse_args(argv)
    OUT.mkdir(parents=True, exist_ok=True)
    default = Scene(load_config(), "default")
    panda = Scene(load_config(DATA_DIR / "configs" / "panda.toml"), "panda")

    rows = timing(default, panda, args.rounds)
    print(f"\n## 1. ns per call (median of {args.rounds} interleaved rounds, min-max)\n")
    print("| path | median ns | min | max | ratio |")
    print("| --- | ---: | ---: | ---: | ---: |")
    base_step = statistics.median(rows["default: C nnvsic_step nnvsic"])
    base_fk = {t: statistics.median(rows[f"{t}: C FK + J arm 1"]) for t in ("default", "panda")}
    for name, vals in rows.items():
        med = statistics.median(vals)
        tag = name.split(":")[0]
        ref = base_fk[tag] if "FK + J" in name else base_step
        what = "x C FK+J" if "FK + J" in name else "x C step nnvsic"
        print(f"| {name} | {med:,.0f} | {min(vals):,.0f} | {max(vals):,.0f} | "
              f"{med / ref:.2f} {what} |")

    instr = instructions(default, panda)
    print("\n## 2. instructions per call (callgrind, -O2 -march=x86-64-v3)\n")
    print("| path | instructions |")
    print("| --- | ---: |")
    for name, v in instr.items():
        print(f"| {name} | {_fmt(v)} |")

    mem = memory(default)
    print("\n## 3. memory (default scene)\n")
    print("| what | bytes or count |")
    print("| --- | ---: |")
    for name, v in mem.items():
        print(f"| {name} | {_fmt(None if v is None else float(v))} |")

    results: dict[str, object] = {
        "timing_ns": {k: {"median": statistics.median(v), "min": min(v), "max": max(v)}
                      for k, v in rows.items()},
        "instructions": instr, "memory": mem}
    if not args.no_scaling:
        sc = scaling(max(3, args.rounds // 2))
        print("\n## 4. scaling of nnvsic_step (NNVSIC)\n")
        print("| case | DOF per arm | WNN nodes | median ns | instructions |")
        print("| --- | ---: | ---: | ---: | ---: |")
        for r in sc:
            print(f"| {r['case']} | {r['dof']} | {r['nodes']} | {_fmt(float(r['ns']))} | "  # type: ignore
                  f"{_fmt(r['instructions'])} |")  # type: ignore[arg-type]
        plot_scaling(sc, OUT / "scaling.png")
        print(f"\nplot: {OUT / 'scaling.png'}")
        results["scaling"] = sc

    peer: list[dict[str, object]] = []
    if not args.no_peer:
        peer = fair_peer(default, args.rounds)
        print("\n## 5. fair peer: FK + J of arm 1 (9-DOF), both sides built with the same flags\n")
        print("| flags | Pinocchio path | ours ns | Pinocchio ns | time ratio | ours instr | "
              "Pinocchio instr | instr ratio |")
        print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
        for r in peer:
            print(f"| {r['flags']} | {r['path']} | {_fmt(float(r['ours_ns']))} | "  # type: ignore
                  f"{_fmt(float(r['pin_ns']))} | {float(r['time_ratio']):.2f} | "  # type: ignore
                  f"{_fmt(r['ours_instr'])} | {_fmt(r['pin_instr'])} | "  # type: ignore[arg-type]
                  f"{_fmt(r['instr_ratio'], 2)} |")  # type: ignore[arg-type]
        print(f"\ninstructions counted on builds with {COUNT_FLAGS['-O3 -march=native']!r} for "
              "the -O3 -march=native rows (valgrind cannot run AVX-512)")
        results["fair_peer"] = peer

    results["plant_cost"] = _plant_cost(max(3, args.rounds // 2))

    cycle_ns = statistics.median(rows["default: C cycle alone nnvsic"])
    step_instr = instr["default: nnvsic_step nnvsic"]
    goals = [
        (f"fused NNVSIC step (nnvsic_step), 9-DOF scene, -O2: <= {STEP_GOAL_INSTR:,} "
         f"instructions (measured {_fmt(step_instr)})",
         (step_instr or 1e18) <= STEP_GOAL_INSTR),
        (f"fused NNVSIC step, median <= {STEP_GOAL_NS:,.0f} ns (measured {base_step:,.0f})",
         base_step <= STEP_GOAL_NS),
        (f"NNVSIC cycle alone (nnvsic_cycle_eval: FK + stages), median <= 2,000 ns (measured "
         f"{cycle_ns:,.0f})", cycle_ns <= 2000.0),
        (f"NNVSIC cycle alone <= 12,000 instructions (measured "
         f"{_fmt(instr['default: cycle alone nnvsic'])})",
         (instr["default: cycle alone nnvsic"] or 1e18) <= 12000),
    ]
    for label in FLAG_SETS:
        mine = [r for r in peer if r["flags"] == label]
        if not mine:
            continue
        by_time = min(mine, key=lambda x: float(x["pin_ns"]))  # type: ignore[arg-type]
        counted = [r for r in mine if r["instr_ratio"] is not None]
        by_instr = min(counted, key=lambda x: float(x["pin_instr"])) if counted else None  # type: ignore[arg-type]
        t_ratio = float(by_time["time_ratio"])  # type: ignore[arg-type]
        i_ratio = None if by_instr is None else float(by_instr["instr_ratio"])  # type: ignore[arg-type]
        goals.append((f"compiled FK + J >= 3x cheaper than Pinocchio's fastest path, {label}, in "
                      f"time ({t_ratio:.2f}x against {by_time['path']}) and in instructions "
                      f"({_fmt(i_ratio, 2)}x against "
                      f"{'-' if by_instr is None else by_instr['path']})",
                      t_ratio >= 3.0 and i_ratio is not None and i_ratio >= 3.0))
    ref_ns = statistics.median(rows["default: Python reference cycle nnvsic"])
    goals.append((f"Python reference >= 100x slower than the C step (measured "
                  f"{ref_ns / base_step:,.0f}x)", ref_ns >= 100 * base_step))
    print("\n## goals\n")
    for text, ok in goals:
        print(f"- [{'x' if ok else ' '}] {'met' if ok else 'missed'}: {text}")
    results["goals"] = {t: ok for t, ok in goals}
    if not args.no_sim_cost:
        sys.path.insert(0, str(ROOT / "bench"))
        from sim_cost import sim_cost_section

        results["sim_cost"] = sim_cost_section()
    (OUT / "results.json").write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
