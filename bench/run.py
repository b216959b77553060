"""Benchmarks of the compiled library against the Python paths: medians, ratios, instructions.

Run by ``make bench`` (after ``make build``). Rounds of every measured path are interleaved,
so that the machine's load hits them alike; the table gives medians over rounds and ratios
to the compiled cycle, measured in the same run.
"""

from __future__ import annotations

import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from modelgen.config import load_config  # noqa: E402
from modelgen.cycle_layout import METHODS, default_params, initial_state  # noqa: E402
from modelgen.reference.cycle import ReferenceCycle  # noqa: E402
from modelgen.reference.kinematics import ToolKinematics  # noqa: E402
from modelgen.robots import build_scene  # noqa: E402
from modelgen.symbolic.cycle import build_cycle_function  # noqa: E402
from modelgen.symbolic.kinematics import build_fk_function  # noqa: E402

ROUNDS = 7


def _compile(out: Path) -> Path:
    exe = out / "bench_c"
    cmd = ["cc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror",
           f"-I{ROOT / 'runtime' / 'include'}", f"-I{ROOT / 'generated'}",
           str(ROOT / "bench" / "bench_c.c"), str(ROOT / "build" / "libnnvsic.a"), "-lm",
           "-o", str(exe)]
    subprocess.run(cmd, check=True)
    return exe


def _c_ns(cmd: list[str]) -> float:
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return statistics.median(float(line.split()[1]) for line in out.splitlines())


def _py_ns(fn: Callable[[int], object], calls: int) -> float:
    t0 = time.perf_counter_ns()
    for k in range(calls):
        fn(k)
    return (time.perf_counter_ns() - t0) / calls


def _callgrind(cmd: list[str], symbol: str, calls: int, tmp: Path) -> float | None:
    """Instructions per call of ``symbol`` (inclusive), counted by callgrind."""
    if shutil.which("valgrind") is None:
        return None
    out = tmp / "callgrind.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                    f"--toggle-collect={symbol}", *cmd], check=True, capture_output=True)
    text = out.read_text()
    m = re.search(r"^summary:\s+(\d+)", text, re.MULTILINE)
    return int(m.group(1)) / calls if m else None


def main() -> int:
    """Measure every path, interleaved, and print the table."""
    cfg = load_config()
    arms = build_scene(cfg)
    params = default_params(cfg, arms)
    state = initial_state(cfg, arms)
    rng = np.random.default_rng(0)
    qs = [(arms[0].random_q(rng), arms[1].random_q(rng)) for _ in range(64)]
    f1 = np.array([0.0, 20.0, 0, 0, 0, 0])
    f2 = -f1
    xod = np.array(cfg.object.pose0)
    zero = np.zeros(6)

    kin_ref = ToolKinematics(arms[0])
    kin_cas = build_fk_function(arms[0], "fk")
    refs = {m: ReferenceCycle(cfg, arms, m) for m in METHODS}
    cas = {m: build_cycle_function(cfg, arms, m) for m in METHODS}

    def args(k: int) -> tuple[np.ndarray, ...]:
        q1, q2 = qs[k % len(qs)]
        return (q1, q2, f1, f2, xod, zero, zero, state, params)

    rows: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp_s:
        tmp = Path(tmp_s)
        exe = _compile(tmp)
        (tmp / "params.txt").write_text("\n".join(repr(float(x)) for x in params))
        (tmp / "state.txt").write_text("\n".join(repr(float(x)) for x in state))
        files = [str(tmp / "params.txt"), str(tmp / "state.txt")]
        for _ in range(ROUNDS):
            rows.setdefault("C  FK + J, arm 1", []).append(
                _c_ns([str(exe), "kin", "3", "20000"]))
            rows.setdefault("Py Pinocchio FK + J, arm 1", []).append(
                _py_ns(lambda k: kin_ref(qs[k % 64][0]), 1000))
            rows.setdefault("Py CasADi Function FK + J, arm 1", []).append(
                _py_ns(lambda k: kin_cas(qs[k % 64][0]), 1000))
            for i, m in enumerate(METHODS):
                rows.setdefault(f"C  cycle {m}", []).append(
                    _c_ns([str(exe), "cycle", str(i), "3", "5000", *files]))
                rows.setdefault(f"Py reference cycle {m}", []).append(
                    _py_ns(lambda k, m=m: refs[m].step(*args(k)), 100))  # type: ignore[misc]
                rows.setdefault(f"Py CasADi Function cycle {m}", []).append(
                    _py_ns(lambda k, m=m: cas[m](*args(k)), 100))  # type: ignore[misc]
        instr = {"C  FK + J, arm 1": _callgrind([str(exe), "kin", "1", "1000"],
                                                "nnvsic_kin_tool_pose", 1000, tmp)}
        for i, m in enumerate(METHODS):
            instr[f"C  cycle {m}"] = _callgrind([str(exe), "cycle", str(i), "1", "200", *files],
                                                "nnvsic_cycle_eval", 200, tmp)

    print(f"scene '{cfg.scene.name}': {arms[0].n} + {arms[1].n} joints, WNN of "
          f"{cfg.nnvsic.n_nodes} nodes; median ns per call over {ROUNDS} interleaved rounds")
    print(f"{'path':34s} {'median ns':>11s} {'min':>10s} {'max':>10s} {'x C cycle':>10s} "
          f"{'instr/call':>11s}")
    for name, vals in rows.items():
        method = name.split()[-1]
        base = statistics.median(rows[f"C  cycle {method}"]) if method in METHODS else \
            statistics.median(rows["C  FK + J, arm 1"])
        med = statistics.median(vals)
        ins = instr.get(name)
        ins_s = f"{ins:11.0f}" if ins is not None else f"{'':11s}"
        print(f"{name:34s} {med:11.0f} {min(vals):10.0f} {max(vals):10.0f} {med / base:10.1f} "
              f"{ins_s}")
    print("ratios: to the C cycle of the same method (FK rows: to the C FK + J)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
