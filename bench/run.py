"""Benchmarks of the compiled library: ns per call, medians over interleaved rounds."""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from modelgen.config import load_config  # noqa: E402
from modelgen.reference.kinematics import ToolKinematics  # noqa: E402
from modelgen.robots import build_scene  # noqa: E402
from modelgen.symbolic.kinematics import build_fk_function  # noqa: E402


def _compile_c_bench(out: Path) -> Path:
    exe = out / "bench_kin"
    cmd = ["cc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror",
           f"-I{ROOT / 'runtime' / 'include'}", f"-I{ROOT / 'generated'}",
           str(ROOT / "bench" / "bench_kin.c"), str(ROOT / "build" / "libnnvsic.a"),
           "-lm", "-o", str(exe)]
    subprocess.run(cmd, check=True)
    return exe


def _python_ns(fn: object, args: list[np.ndarray], calls: int) -> float:
    f = fn  # a callable taking one q
    t0 = time.perf_counter_ns()
    for k in range(calls):
        f(args[k % len(args)])  # type: ignore[operator]
    return (time.perf_counter_ns() - t0) / calls


def main() -> int:
    """Run every benchmark, interleaving rounds, and print medians and ratios."""
    cfg = load_config()
    arm = build_scene(cfg)[0]
    rng = np.random.default_rng(0)
    qs = [arm.random_q(rng) for _ in range(64)]
    ref = ToolKinematics(arm)
    fk = build_fk_function(arm, "fk")
    rounds = 9
    c_ns: list[float] = []
    pin_ns: list[float] = []
    cas_ns: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        exe = _compile_c_bench(Path(tmp))
        for _ in range(rounds):
            out = subprocess.run([str(exe), "3", "20000"], check=True, capture_output=True,
                                 text=True).stdout
            c_ns.append(statistics.median(float(line.split()[1]) for line in out.splitlines()))
            pin_ns.append(_python_ns(ref, qs, 2000))
            cas_ns.append(_python_ns(fk, qs, 2000))
    rows = [
        ("compiled C nnvsic_kin_tool_pose (FK + J, 9-DOF)", c_ns),
        ("Pinocchio from Python (framesFK + frameJacobian)", pin_ns),
        ("CasADi Function called from Python", cas_ns),
    ]
    base = statistics.median(c_ns)
    print(f"scene '{cfg.scene.name}', arm 1, {arm.n} joints; medians of {rounds} "
          "interleaved rounds")
    print(f"{'what':52s} {'median ns':>10s} {'min':>9s} {'max':>9s} {'x C':>7s}")
    for name, vals in rows:
        med = statistics.median(vals)
        print(f"{name:52s} {med:10.1f} {min(vals):9.1f} {max(vals):9.1f} {med / base:7.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
