"""Reference vectors for the firmware test: a short closed loop of the Python controller.

Runs :class:`modelgen.reference.controller.ReferenceController` (the Python twin of
``nnvsic_step``, not the C library) on the default config through ``N_CYCLES`` cycles of a
deterministic closed loop, and writes

- ``vectors.h``: the inputs of every cycle as ``nnvsic_input`` initialisers, and the expected
  outputs (``q_cmd1``, ``q_cmd2``, ``diag f_I``, status), for the QEMU test image
  (``firmware/test_main.c``);
- ``vectors.json``: the same expected outputs, for ``tests/test_firmware.py``.

The loop (kept simple, every number below):

- joints follow the command with a first-order servo lag of ``SERVO_TAU`` (like
  tests/test_cycle_equivalence.py);
- the object is a box fixed at ``object.pose0`` of true width ``BOX_WIDTH`` along {W} y, a
  spring of ``BOX_STIFFNESS`` on each tool point that penetrates it; the wrench the robot
  exerts on the box is converted into the raw reading of its F/T sensor (inverse of step 5
  of docs/runtime.md, with the sensor mounting of the config);
- ``NNVSIC_CMD_GRASP`` at cycle 0 (firmware/test_main.c issues it after ``nnvsic_init``):
  tare at rest, approach, squeeze, hold;
- the desired object pose oscillates in z (``LIFT_AMPLITUDE``, ``LIFT_HZ``), followed in HOLD;
- two events exercise the safety layer: a NaN in sensor 1 at ``NAN_CYCLE``
  (``NNVSIC_E_NONFINITE``), and the box stiffening ``STIFFEN_FACTOR`` times from
  ``STIFFEN_CYCLE`` on, which trips the internal-force limit (``NNVSIC_E_FORCE_LIMIT``, latched,
  the arms retreat until the end).

Usage: ``python firmware/make_vectors.py [--out build/fw] [--cycles 200]``.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from modelgen.reference.controller import ReferenceController
from modelgen.reference.kinematics import ToolKinematics

Array = npt.NDArray[np.float64]

REPO_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUT = REPO_ROOT / "build" / "fw"
METHOD = "nnvsic"
N_CYCLES = 400
SERVO_TAU = 0.02
"""Time constant of the joints' first-order lag (s)."""
BOX_WIDTH = 0.22
"""True width of the box along {W} y (m): equal to the config's estimate, contact at the end of
the approach (GRASP at cycle 0: the tare at rest, 40 cycles, then 80 of approach)."""
BOX_STIFFNESS = 4500.0
"""Contact stiffness of each face (N/m)."""
LIFT_AMPLITUDE = 0.01
LIFT_HZ = 1.0
NAN_CYCLE = 250
STIFFEN_CYCLE = 330
STIFFEN_FACTOR = 10.0


@dataclass
class Vectors:
    """Inputs and expected outputs of every cycle (lists of float, one entry per cycle)."""

    digest: str
    method: str
    nq1: int
    nq2: int
    inputs: list[dict[str, list[float]]] = field(default_factory=list)
    """``q1, q2, w1, w2, xod, dxod, ddxod`` and ``seq`` ([seq1, seq2]) of each cycle."""
    expected: list[dict[str, list[float]]] = field(default_factory=list)
    """``q_cmd1, q_cmd2, f_I`` ([f_I]) and ``status`` ([status]) of each cycle."""


def _sensor_reading(ctl: ReferenceController, arm: int, force: Array, rot_t: Array) -> Array:
    """Raw sensor wrench that step 5 of docs/runtime.md turns into ``force`` (at T_i, {W})."""
    r_ts, p_ts, sign = ctl.runtime.sensors[arm]
    rot_ws = rot_t @ r_ts.reshape(3, 3, order="F")
    f_w = sign * force[:3]
    tau_w = sign * force[3:] - np.cross(rot_t @ p_ts, f_w)
    return np.concatenate([rot_ws.T @ f_w, rot_ws.T @ tau_w])


def make_vectors(n_cycles: int = N_CYCLES) -> Vectors:
    """Run the closed loop of the module docstring; return every cycle's inputs and outputs."""
    ctl = ReferenceController.from_config(method=METHOD)
    cfg, arms = ctl.cfg, ctl.arms
    kin = (ToolKinematics(arms[0]), ToolKinematics(arms[1]))
    dt = float(cfg.scene.dt)
    alpha = 1.0 - math.exp(-dt / SERVO_TAU)
    centre_y = float(cfg.object.pose0[1])
    q = [arms[0].q_rest.astype(float).copy(), arms[1].q_rest.astype(float).copy()]
    vec = Vectors(digest=cfg.digest, method=METHOD, nq1=arms[0].n, nq2=arms[1].n)
    omega = 2.0 * math.pi * LIFT_HZ
    assert ctl.command("grasp") == 0  # as firmware/test_main.c does after nnvsic_init
    for i in range(n_cycles):
        stiffness = BOX_STIFFNESS * (STIFFEN_FACTOR if i >= STIFFEN_CYCLE else 1.0)
        poses = [kin[k](q[k]) for k in range(2)]
        pen = (max(0.0, float(poses[0][0][1]) - (centre_y - 0.5 * BOX_WIDTH)),
               max(0.0, (centre_y + 0.5 * BOX_WIDTH) - float(poses[1][0][1])))
        forces = (np.array([0.0, stiffness * pen[0], 0.0, 0.0, 0.0, 0.0]),
                  np.array([0.0, -stiffness * pen[1], 0.0, 0.0, 0.0, 0.0]))
        w = [_sensor_reading(ctl, k, forces[k], poses[k][1]) for k in range(2)]
        if i == NAN_CYCLE:
            w[0][0] = math.nan
        t = i * dt
        xod = np.array(cfg.object.pose0, dtype=float)
        dxod, ddxod = np.zeros(6), np.zeros(6)
        xod[2] += LIFT_AMPLITUDE * math.sin(omega * t)
        dxod[2] = LIFT_AMPLITUDE * omega * math.cos(omega * t)
        ddxod[2] = -LIFT_AMPLITUDE * omega**2 * math.sin(omega * t)
        seq = i + 1
        res = ctl.step(q[0], q[1], w[0], w[1], xod, dxod, ddxod, seq1=seq, seq2=seq)
        vec.inputs.append({
            "q1": q[0].tolist(), "q2": q[1].tolist(), "w1": w[0].tolist(), "w2": w[1].tolist(),
            "xod": xod.tolist(), "dxod": dxod.tolist(), "ddxod": ddxod.tolist(),
            "seq": [float(seq), float(seq)],
        })
        vec.expected.append({
            "q_cmd1": res.q_cmd1.tolist(), "q_cmd2": res.q_cmd2.tolist(),
            "f_I": [float(res.diag["f_I"])], "status": [float(res.status)],
        })
        q = [q[0] + alpha * (res.q_cmd1 - q[0]), q[1] + alpha * (res.q_cmd2 - q[1])]
    return vec


def _real(v: float) -> str:
    """A C literal of nnvsic_real: shortest round-trip decimal (float builds round it once)."""
    if math.isnan(v):
        return "(nnvsic_real)NAN"
    return f"NNVSIC_R({float(v)!r})"


def _reals(values: list[float]) -> str:
    return "{ " + ", ".join(_real(v) for v in values) + " }"


def _doubles(values: list[float]) -> str:
    return "{ " + ", ".join(repr(float(v)) for v in values) + " }"


def header_text(vec: Vectors) -> str:
    """The C header ``vectors.h`` (inputs and expected outputs of every cycle)."""
    n = len(vec.inputs)
    lines = [
        "/* Reference vectors of the firmware test: written by firmware/make_vectors.py from the",
        " * Python ReferenceController (do not edit). Included by firmware/test_main.c only. */",
        "#ifndef NNVSIC_VECTORS_H",
        "#define NNVSIC_VECTORS_H",
        "",
        "#include <math.h>",
        "#include <stdint.h>",
        "",
        '#include "nnvsic.h"',
        "",
        f"#define NNVSIC_VEC_N {n}",
        f'#define NNVSIC_VEC_DIGEST "{vec.digest}"',
        f"#define NNVSIC_VEC_METHOD NNVSIC_METHOD_{vec.method.upper()}",
        f"#define NNVSIC_VEC_NQ1 {vec.nq1}",
        f"#define NNVSIC_VEC_NQ2 {vec.nq2}",
        "",
        "static const nnvsic_input nnvsic_vec_in[NNVSIC_VEC_N] = {",
    ]
    for inp in vec.inputs:
        fields = ", ".join(f".{k} = {_reals(inp[k])}"
                           for k in ("q1", "q2", "w1", "w2", "xod", "dxod", "ddxod"))
        seq = [int(s) for s in inp["seq"]]
        lines.append(f"    {{ {fields}, .seq1 = {seq[0]}u, .seq2 = {seq[1]}u }},")
    lines += ["};", "",
              "/* Expected outputs (double, as the reference computed them). */",
              "static const double nnvsic_vec_q_cmd1[NNVSIC_VEC_N][NNVSIC_VEC_NQ1] = {"]
    lines += [f"    {_doubles(e['q_cmd1'])}," for e in vec.expected]
    lines += ["};", "static const double nnvsic_vec_q_cmd2[NNVSIC_VEC_N][NNVSIC_VEC_NQ2] = {"]
    lines += [f"    {_doubles(e['q_cmd2'])}," for e in vec.expected]
    lines += ["};", "static const double nnvsic_vec_f_I[NNVSIC_VEC_N] = {"]
    lines += [f"    {e['f_I'][0]!r}," for e in vec.expected]
    lines += ["};", "static const int32_t nnvsic_vec_status[NNVSIC_VEC_N] = {"]
    lines += [f"    {int(e['status'][0])}," for e in vec.expected]
    lines += ["};", "", "#endif /* NNVSIC_VECTORS_H */", ""]
    return "\n".join(lines)


def write_vectors(vec: Vectors, out_dir: Path) -> tuple[Path, Path]:
    """Write ``vectors.h`` and ``vectors.json`` into ``out_dir``; return their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    header = out_dir / "vectors.h"
    header.write_text(header_text(vec))
    data = out_dir / "vectors.json"
    data.write_text(json.dumps({"digest": vec.digest, "method": vec.method,
                                "expected": vec.expected}, allow_nan=False))
    return header, data


def main() -> None:
    """Command line: write the vectors (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output folder")
    parser.add_argument("--cycles", type=int, default=N_CYCLES, help="closed-loop cycles")
    args = parser.parse_args()
    header, data = write_vectors(make_vectors(args.cycles), args.out)
    print(f"wrote {header} and {data}")


if __name__ == "__main__":
    main()
