"""What a push does to the true squeeze, on the analytic plant and on MuJoCo.

For each plant and each push kind, one case runs twice with the same seed: once without
pushes and once with one push (``--t0``, ``--duration``, the peak of each kind). The script
prints the largest deviation of the true squeeze (``f_true``, the mean of the two normal
contact forces) and of each normal force N1, N2 from the run without the push, over
[t0, t0 + duration + 1 s], and how far the object moved along y_O and z of {W}. At the
sample where the squeeze changed most it splits the change by where it comes from: the true
squeeze is k_e / 2 times the closure w - (p_T2 - p_T1) . y_O of the two tool points (the
contacts are in series), so ``commanded`` is k_e / 2 times the change of the closure of the
commanded tool points (what the controller asked) and ``tracking`` the rest (the arms' own
tracking error; on MuJoCo also the compliance of its contacts beside the plates' springs).

``--mujoco KEY=VALUE`` changes a field of :class:`modelgen.sim.plants.mujoco.MujocoSettings`
for the MuJoCo runs (``condim=3``, ``cone=pyramidal``, ``solref_timeconst=0.02``,
``armature=0``, ``servo_angle=0.0005``): the knobs docs/simulation.md ("Why the plants
disagree on a push") turned one at a time. ``--set KEY=VALUE`` adds a scenario override to
both plants (``plant.servo.tau_scale2=[2]``).

``.venv/bin/python bench/push_coupling.py`` (the held plastic box, push at 6 s) or
``... --t0 35 --end 38`` (the campaign's first push, on the circle).
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from modelgen.experiments.case import run_case  # noqa: E402
from modelgen.sim.world import PUSH_KINDS  # noqa: E402

PEAKS = {"z": -20.0, "squeeze": 20.0, "twist": 1.0}
"""Peak of each push kind: the campaign's 20 N (down for ``z``) and 1 N m for the twist."""


@contextlib.contextmanager
def mujoco_settings(changes: dict[str, Any]) -> Iterator[None]:
    """Within the block, every MuJoCo plant is built with ``changes`` to its settings."""
    if not changes:
        yield
        return
    from modelgen.sim.plants import mujoco as mjp

    original = mjp.MujocoSettings
    base = original()
    fields = {f.name: f for f in dataclasses.fields(base)}
    typed = {}
    for key, value in changes.items():
        if key not in fields:
            raise SystemExit(f"--mujoco {key}: not a field of MujocoSettings "
                             f"({', '.join(fields)})")
        typed[key] = type(getattr(base, key))(value)

    def patched() -> Any:
        return dataclasses.replace(base, **typed)

    mjp.MujocoSettings = patched  # type: ignore[assignment,misc]
    try:
        yield
    finally:
        mjp.MujocoSettings = original  # type: ignore[misc]


def deviation(obj: str, plant: str, kind: str, *, t0: float, duration: float, end: float,
              peak: float, seed: int, method: str, extra: dict[str, str]) -> dict[str, float]:
    """The push's effect: largest |x(push) - x(no push)| of f_true, N1, N2, obj_y, obj_z."""
    def run(pushes: str) -> Any:
        overrides = {**extra, "plant.pushes": pushes}
        return run_case(obj, "circle", method, plant=plant, duration=end, seed=seed,
                        overrides=overrides).trace

    base = run("[]")
    pushed = run(json.dumps([[t0, duration, peak, kind]]))
    t = base["t"]
    window = (t >= t0) & (t <= t0 + duration + 1.0)
    out = {}
    for name in ("f_true", "N1", "N2", "obj_y", "obj_z"):
        d = pushed[name][window] - base[name][window]
        out[name] = float(d[np.argmax(np.abs(d))])
    # where the change of the squeeze comes from, at its largest: f_true = (k_e / 2) times
    # the closure w - (p_T2 - p_T1) . y_O of the two tools; the closure of the commanded tool
    # points is what the controller asked, the rest is the arms' tracking error
    k_e = run_case(obj, "circle", method, duration=0.005).scenario.plant.obj.stiffness
    closure: dict[str, list[np.ndarray]] = {"true": [], "cmd": []}
    for tr in (base, pushed):
        y_o = np.array([pin.rpy.rpyToMatrix(r, p, y)[:, 1] for r, p, y in zip(
            tr["obj_roll"], tr["obj_pitch"], tr["obj_yaw"], strict=True)])
        for key, prefix in (("true", "tool"), ("cmd", "cmdtool")):
            gap = tr.columns(f"{prefix}2_", ("x", "y", "z")) - tr.columns(
                f"{prefix}1_", ("x", "y", "z"))
            closure[key].append(-np.sum(gap * y_o, axis=1))
    d = pushed["f_true"][window] - base["f_true"][window]
    k = int(np.flatnonzero(window)[np.argmax(np.abs(d))])
    out["commanded"] = 0.5 * k_e * float(closure["cmd"][1][k] - closure["cmd"][0][k])
    out["tracking"] = 0.5 * k_e * float((closure["true"][1][k] - closure["cmd"][1][k])
                                        - (closure["true"][0][k] - closure["cmd"][0][k]))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--object", default="plastic")
    ap.add_argument("--method", default="nnvsic")
    ap.add_argument("--plants", default="analytic,mujoco")
    ap.add_argument("--kinds", default=",".join(PUSH_KINDS))
    ap.add_argument("--t0", type=float, default=6.0, help="push start (s)")
    ap.add_argument("--duration", type=float, default=2.0, help="push length (s)")
    ap.add_argument("--end", type=float, default=9.0, help="simulated time (s)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--mujoco", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args(argv)
    changes = dict(item.split("=", 1) for item in args.mujoco)
    extra = dict(item.split("=", 1) for item in args.set)
    print(f"{args.object}, {args.method}, push at {args.t0} s for {args.duration} s"
          f"{', MuJoCo ' + str(changes) if changes else ''}{', ' + str(extra) if extra else ''}")
    print(f"{'plant':9} {'kind':8} {'peak':>6}  {'f_true':>8} {'N1':>8} {'N2':>8}"
          f" {'obj_y mm':>9} {'obj_z mm':>9}  {'commanded':>9} {'tracking':>9}")
    for plant in args.plants.split(","):
        for kind in args.kinds.split(","):
            with mujoco_settings(changes if plant == "mujoco" else {}):
                d = deviation(args.object, plant, kind, t0=args.t0, duration=args.duration,
                              end=args.end, peak=PEAKS[kind], seed=args.seed,
                              method=args.method, extra=extra)
            print(f"{plant:9} {kind:8} {PEAKS[kind]:6.1f}  {d['f_true']:+8.3f} {d['N1']:+8.3f}"
                  f" {d['N2']:+8.3f} {1e3 * d['obj_y']:+9.2f} {1e3 * d['obj_z']:+9.2f}"
                  f"  {d['commanded']:+9.3f} {d['tracking']:+9.3f}",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
