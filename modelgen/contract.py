"""The runtime's contract in Python: status codes, output flags and one step's result.

Both controllers (the C library through :mod:`modelgen.binding`, the Python twin in
:mod:`modelgen.reference.controller`) return a :class:`StepResult`; the simulator drives either
through :class:`ControllerLike`. The codes mirror runtime/include/nnvsic_types.h and
runtime/include/nnvsic.h (tests/test_runtime.py checks them against the C library).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from modelgen.config import SceneConfig
from modelgen.cycle_layout import CycleLayout
from modelgen.robots import ArmModel

Array = npt.NDArray[np.float64]

STATUS_NAMES = {
    0: "NNVSIC_OK", 1: "NNVSIC_W_CMD_LIMITED", 2: "NNVSIC_W_JOINT_LIMIT", 3: "NNVSIC_W_TRACKING",
    -1: "NNVSIC_E_ARG", -2: "NNVSIC_E_EVAL",
    -3: "NNVSIC_E_NONFINITE", -4: "NNVSIC_E_JOINT_RANGE", -5: "NNVSIC_E_WRENCH_RANGE",
    -6: "NNVSIC_E_STALE_SENSOR", -7: "NNVSIC_E_FORCE_LIMIT", -8: "NNVSIC_E_PARAMS",
    -9: "NNVSIC_E_NOT_INIT", -10: "NNVSIC_E_ABI", -11: "NNVSIC_E_METHOD",
    -12: "NNVSIC_E_PHASE",
}
"""The ``nnvsic_status`` codes of runtime/include/nnvsic_types.h."""
STATUS = {name: code for code, name in STATUS_NAMES.items()}
FLAGS = {"CMD_LIMITED": 1 << 0, "JOINT_LIMIT1": 1 << 1, "JOINT_LIMIT2": 1 << 2,
         "TRACKING1": 1 << 3, "TRACKING2": 1 << 4, "TARING": 1 << 5, "TARE_ABORTED": 1 << 6}
"""The ``NNVSIC_FLAG_*`` bits of ``nnvsic_output.flags`` (runtime/include/nnvsic.h)."""
PHASES = ("IDLE", "TARE", "APPROACH", "SQUEEZE", "HOLD", "RELEASE", "RETREAT", "FAULT")
"""The lifecycle's phases in the order of their ``NNVSIC_PHASE_*`` values (0 ..)."""
PHASE = {name: k for k, name in enumerate(PHASES)}
PHASE_NAMES = {k: f"NNVSIC_PHASE_{name}" for k, name in enumerate(PHASES)}
"""``nnvsic_phase_name`` of each phase value."""
COMMANDS = {"grasp": 1, "release": 2, "tare": 3, "clear": 4}
"""The ``NNVSIC_CMD_*`` values of ``nnvsic_command`` (runtime/include/nnvsic_types.h)."""


@dataclass
class StepResult:
    """Outputs of one step (both backends).

    Attributes
    ----------
    q_cmd1, q_cmd2
        Joint commands (rad|m): new, or the last safe command on a fault.
    status
        ``nnvsic_status`` (0 ok, > 0 warning, < 0 fault); ``status_name`` its name.
    diag
        Diagnostics by name (docs/cycle.md §9), the last good ones on a fault: a Python float
        for a one-element block (``f_I``, ``K1``, ``contact1``), else an array.
    have_command
        False until a command was ever computed.
    flags
        ``NNVSIC_FLAG_*`` bits of the cycle (:data:`FLAGS`; 0 on a fault).
    sat_joint
        Per arm, the first joint (0-based, q order) whose command sits at its limit; -1: none.
    track_err
        Per arm, distance of the measured tool point from its commanded point (2,), m.
    ft
        Per sensor, the front-end's output in its frame (6,), N, N m.
    phase, phase_name
        The ``NNVSIC_PHASE_*`` of this cycle's command and its name.
    """

    q_cmd1: Array
    q_cmd2: Array
    status: int
    status_name: str
    diag: dict[str, Any]
    have_command: bool
    flags: int = 0
    sat_joint: tuple[int, int] = (-1, -1)
    track_err: Array = field(default_factory=lambda: np.zeros(2))
    ft: tuple[Array, Array] = field(default_factory=lambda: (np.zeros(6), np.zeros(6)))
    phase: int = 0
    phase_name: str = "NNVSIC_PHASE_IDLE"


class StepResultLike(Protocol):
    """What ``Controller.step`` returns."""

    q_cmd1: Array
    q_cmd2: Array
    status: int
    diag: dict[str, Any]


class ControllerLike(Protocol):
    """The controller API that the simulator drives (both backends have it)."""

    cfg: SceneConfig
    arms: tuple[ArmModel, ArmModel]
    layout: CycleLayout
    params: Array

    def step(self, q1: npt.ArrayLike, q2: npt.ArrayLike, w1: npt.ArrayLike, w2: npt.ArrayLike,
             xod: npt.ArrayLike, dxod: npt.ArrayLike, ddxod: npt.ArrayLike,
             seq1: int | None = None, seq2: int | None = None) -> Any:
        """One control cycle."""
        ...

    def reset(self) -> None:
        """Back to the initial state."""
        ...

    def command(self, cmd: str | int) -> int:
        """A lifecycle command (``nnvsic_command``); returns the status."""
        ...
