"""Cost of the plants: time per control period and per 90 s case, analytic beside MuJoCo.

Each round drives both plants, interleaved, through the same recorded commands of a closed
loop (the C controller's NNVSIC on the plastic box, circle, from the start: approach,
squeeze, release, carrying), so only the plant is timed (CPU time of the process):
``read_joints``, ``read_sensors``, ``command`` and ``advance`` for every 5 ms control period.
The median over the rounds of the time per period, and the same times the 18,000 periods of
a 90 s case, are printed with their ratio. ``bench/run.py`` calls :func:`report`.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from modelgen.reference.sensor import SensorMount  # noqa: E402
from modelgen.sim.loop import configure_controller, make_controller  # noqa: E402
from modelgen.sim.plants import make_plant  # noqa: E402
from modelgen.sim.scenarios import make_scenario  # noqa: E402

PERIODS = 600
"""Control periods per round (3 s of the case: the approach, the squeeze, the release)."""

CASE_PERIODS = 18_000
"""Control periods of a 90 s case at 5 ms."""


def _commands(backend: str = "c") -> tuple[Any, Any, list[tuple[np.ndarray, np.ndarray]]]:
    """A closed loop on the analytic plant, recording the joint commands it sends."""
    ctrl = make_controller(backend, "nnvsic")
    scen = make_scenario("plastic", "circle", pose0=tuple(ctrl.cfg.object.pose0))
    ctrl.reset()
    configure_controller(ctrl, scen)
    cfg, arms = ctrl.cfg, ctrl.arms
    mounts = (SensorMount(cfg.arms[0]), SensorMount(cfg.arms[1]))
    plant = make_plant("analytic", cfg, arms, mounts, scen.plant, float(cfg.scene.dt),
                       (arms[0].q_rest, arms[1].q_rest), np.random.default_rng(0))
    cmds = []
    for k in range(PERIODS):
        q1, q2 = plant.read_joints()
        w1, w2 = plant.read_sensors()
        r = ctrl.step(q1, q2, w1, w2, *scen.trajectory(k * 0.005), seq1=k + 1, seq2=k + 1)
        cmds.append((np.array(r.q_cmd1), np.array(r.q_cmd2)))
        plant.command(r.q_cmd1, r.q_cmd2)
        plant.advance()
    return ctrl, scen, cmds


def _time_plant(kind: str, ctrl: Any, scen: Any, cmds: list[tuple[np.ndarray, np.ndarray]]
                ) -> float:
    """CPU seconds per control period of one plant replaying ``cmds`` (build excluded).

    CPU time of this process (single-threaded), so that other load on a shared machine
    counts less than in wall time.
    """
    cfg, arms = ctrl.cfg, ctrl.arms
    mounts = (SensorMount(cfg.arms[0]), SensorMount(cfg.arms[1]))
    plant = make_plant(kind, cfg, arms, mounts, scen.plant, float(cfg.scene.dt),
                       (arms[0].q_rest, arms[1].q_rest), np.random.default_rng(0))
    t0 = time.process_time()
    for c1, c2 in cmds:
        plant.read_joints()
        plant.read_sensors()
        plant.command(c1, c2)
        plant.advance()
    return (time.process_time() - t0) / len(cmds)


def measure(rounds: int = 5) -> dict[str, dict[str, float]]:
    """Median, min and max seconds per control period of each plant over ``rounds``."""
    ctrl, scen, cmds = _commands()
    per: dict[str, list[float]] = {"analytic": [], "mujoco": []}
    for _ in range(rounds):
        for kind in per:
            per[kind].append(_time_plant(kind, ctrl, scen, cmds))
    return {k: {"median": statistics.median(v), "min": min(v), "max": max(v)}
            for k, v in per.items()}


def report(rounds: int = 5) -> dict[str, Any]:
    """Print the plant-cost table (markdown) and return its numbers."""
    res = measure(rounds)
    base = res["analytic"]["median"]
    print(f"\n## plant cost per control period (median of {rounds} interleaved rounds of "
          f"{PERIODS} periods, plastic box, NNVSIC commands)\n")
    print("| plant | CPU ms per 5 ms period | min | max | s per 90 s case | ratio |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for kind, r in res.items():
        print(f"| {kind} | {1e3 * r['median']:.3f} | {1e3 * r['min']:.3f} | "
              f"{1e3 * r['max']:.3f} | {CASE_PERIODS * r['median']:.1f} | "
              f"{r['median'] / base:.2f} |")
    return {"plant_cost_s_per_period": res}


if __name__ == "__main__":
    report()
