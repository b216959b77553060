"""The plant interface that the closed loop drives, and the choice of plant by name.

Two plants provide it: ``analytic`` (:class:`modelgen.sim.plants.analytic.Plant`, our own kinematic
arms behind a first-order servo lag and a point contact with a Coulomb grip) and ``mujoco``
(:class:`modelgen.sim.plants.mujoco.MujocoPlant`, the same scene in the MuJoCo physics engine:
arm dynamics, torque limits, contact geometry and collisions). The controller sees only what
:meth:`PlantLike.read_joints` and :meth:`PlantLike.read_sensors` return, so one loop
(:func:`modelgen.sim.loop.simulate`) runs either.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np
import numpy.typing as npt

from modelgen.errors import NnvsicError

if TYPE_CHECKING:  # light at import: the command line reads PLANTS
    from modelgen.config import SceneConfig
    from modelgen.reference.sensor import SensorMount
    from modelgen.robots import ArmModel
    from modelgen.sim.world import PlantParams

__all__ = ["PLANTS", "PlantLike", "make_plant"]

Array = npt.NDArray[np.float64]

PLANTS = ("analytic", "mujoco")
"""``analytic``: :class:`modelgen.sim.plants.analytic.Plant`; ``mujoco``: the MuJoCo plant (needs
the optional dependency ``mujoco``, ``pip install 'modelgen[mujoco]'``)."""


class PlantLike(Protocol):
    """What :func:`modelgen.sim.loop.simulate` needs from a plant.

    Attributes
    ----------
    t : float
        Plant time (s).
    p_T : list of ndarray
        True tool points of arm 1 and arm 2 in {W} (m), each (3,).
    normal : list of float
        True normal contact force of each tool on the object (N).
    penetration : list of float
        How far each tool has pushed its face in from its rest position (m).
    released : bool
        False while the support holds the object.
    """

    t: float
    p_T: list[Array]
    normal: list[float]
    penetration: list[float]
    released: bool

    def read_joints(self) -> tuple[Array, Array]:
        """Encoder readings of both arms (rad or m), each (n_i,)."""
        ...

    def read_sensors(self) -> tuple[Array, Array]:
        """Raw F/T readings [f; tau] of both sensors in their own frames (N, N m), each (6,)."""
        ...

    def command(self, q_cmd1: npt.ArrayLike, q_cmd2: npt.ArrayLike) -> None:
        """Send the joint commands of this control cycle to the servos."""
        ...

    def advance(self) -> None:
        """Advance the plant by one control period."""
        ...

    @property
    def width(self) -> float:
        """True object width now (m)."""
        ...

    def object_pose(self) -> Array:
        """True object pose [p; rpy] in {W} (m, rad), (6,)."""
        ...

    def squeeze(self) -> float:
        """True internal force: the mean of the two normal contact forces (N)."""
        ...


def make_plant(kind: str, cfg: SceneConfig, arms: tuple[ArmModel, ArmModel],
               mounts: tuple[SensorMount, SensorMount], params: PlantParams, dt: float,
               q0: tuple[Array, Array], rng: np.random.Generator) -> PlantLike:
    """Build the plant ``kind`` of :data:`PLANTS` for a scene, at joint coordinates ``q0``.

    Parameters
    ----------
    kind
        ``analytic`` or ``mujoco``.
    cfg
        The scene config (the MuJoCo plant reads the URDFs and locked joints from it).
    arms
        The nominal arm models.
    mounts
        The F/T sensor mounts of arm 1 and arm 2.
    params
        Every plant parameter (the scenario's).
    dt
        Control period (s).
    q0
        Initial joint coordinates of both arms.
    rng
        Source of the sensor noise.

    Raises
    ------
    NnvsicError
        Unknown plant, or ``mujoco`` without the optional dependency.
    """
    if kind == "analytic":
        from modelgen.sim.plants.analytic import Plant

        return Plant(arms, mounts, params, dt, q0, rng)
    if kind == "mujoco":
        from modelgen.sim.plants.mujoco import MujocoPlant

        return MujocoPlant(cfg, arms, mounts, params, dt, q0, rng)
    raise NnvsicError(f"unknown plant '{kind}' (known: {', '.join(PLANTS)})")
