"""Per-seed draws of what a real cell never knows exactly: F/T biases, arm calibrations.

A campaign or a sweep over several seeds (``--seeds N``) should vary more than the sensor
noise between its runs: two real cells, or one cell on two days, differ in the zero offset of
each force/torque sensor and in each arm's kinematic calibration. :func:`drawn` replaces those
fields of a scenario's plant by draws from the seed (its own random stream, ``[seed,
STREAM]``, independent of the noise's ``seed`` stream), so that both plants and both loops (the
Python one and the compiled one) get the same values: the draw happens before either starts.

What is drawn, and the size of each (standard deviations of zero-mean Gaussians):

- **F/T bias** (each sensor, each of the six components): :data:`BIAS_FORCE_SD` = 0.2 N and
  :data:`BIAS_TORQUE_SD` = 0.005 N m, the size of :class:`modelgen.sim.world.SensorParams`'
  default bias (which is of the order of an ATI Mini45's zero drift between tares). The
  controller tares at the start, so what remains is the bias under the payload's change of
  orientation and the noise.
- **Joint zero offsets** (each joint of each arm, added to ``ArmMismatch.joint_bias``):
  :data:`JOINT_OFFSET_SD` = 0.5 mrad (0.03 degrees). Joint zero offsets dominate the pose
  error of a serial arm (Mooring, Roth and Driels, *Fundamentals of Manipulator
  Calibration*, 1991); 0.5 mrad per joint is a factory-calibrated arm, about 1 mm at the tool
  of a 1 m arm with 7 to 9 joints.
- **Link lengths** (each arm, a factor on every link length, ``ArmMismatch.link_scale``):
  :data:`LINK_SCALE_SD` = 2e-4, 0.2 mm per metre of arm, the tolerance of a machined link.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from modelgen.sim.scenarios import Scenario
from modelgen.sim.world import ArmMismatch, PlantParams

__all__ = ["BIAS_FORCE_SD", "BIAS_TORQUE_SD", "JOINT_OFFSET_SD", "LINK_SCALE_SD", "STREAM",
           "drawn", "drawn_plant"]

BIAS_FORCE_SD = 0.2
"""Standard deviation of each force component of an F/T bias draw (N)."""

BIAS_TORQUE_SD = 0.005
"""Standard deviation of each torque component of an F/T bias draw (N m)."""

JOINT_OFFSET_SD = 0.5e-3
"""Standard deviation of each joint's zero offset (rad)."""

LINK_SCALE_SD = 2e-4
"""Standard deviation of each arm's link-length factor around 1."""

STREAM = 0x5EED
"""Second word of the draws' seed sequence: ``default_rng([seed, STREAM])``."""


def _arm(m: ArmMismatch, n: int, rng: np.random.Generator) -> ArmMismatch:
    bias = list(m.joint_bias) or [0.0]
    if len(bias) == 1:
        bias = bias * n
    if len(bias) != n:
        raise ValueError(f"joint_bias: expected 1 or {n} values, got {len(bias)}")
    offsets = rng.normal(0.0, JOINT_OFFSET_SD, n)
    scale = 1.0 + float(rng.normal(0.0, LINK_SCALE_SD))
    return dataclasses.replace(m, joint_bias=tuple(float(b + o) for b, o in zip(bias, offsets,
                                                                               strict=True)),
                               link_scale=float(m.link_scale * scale))


def drawn_plant(plant: PlantParams, seed: int, dofs: tuple[int, int]) -> PlantParams:
    """The plant with each sensor's bias and each arm's calibration drawn from ``seed``.

    Parameters
    ----------
    plant
        The plant's parameters; its bias and mismatch are the means of the draws.
    seed
        The run's seed (>= 0).
    dofs
        Joint count of arm 1 and arm 2.
    """
    rng = np.random.default_rng([int(seed), STREAM])
    sd = np.array([BIAS_FORCE_SD] * 3 + [BIAS_TORQUE_SD] * 3)
    s = plant.sensor
    v1 = np.asarray(s.bias1, dtype=float) + rng.normal(0.0, 1.0, 6) * sd
    v2 = np.asarray(s.bias2, dtype=float) + rng.normal(0.0, 1.0, 6) * sd
    b1 = (float(v1[0]), float(v1[1]), float(v1[2]), float(v1[3]), float(v1[4]), float(v1[5]))
    b2 = (float(v2[0]), float(v2[1]), float(v2[2]), float(v2[3]), float(v2[4]), float(v2[5]))
    m1 = _arm(plant.mismatch1, dofs[0], rng)
    m2 = _arm(plant.mismatch2, dofs[1], rng)
    return dataclasses.replace(plant, sensor=dataclasses.replace(s, bias1=b1, bias2=b2),
                               mismatch1=m1, mismatch2=m2)


def drawn(scenario: Scenario, dofs: tuple[int, int]) -> Scenario:
    """The scenario with its plant's draws made (:func:`drawn_plant`); as is without draws.

    The result has ``draws`` False, so drawing twice changes nothing more.
    """
    if not scenario.draws:
        return scenario
    return dataclasses.replace(scenario, plant=drawn_plant(scenario.plant, scenario.seed, dofs),
                               draws=False)
