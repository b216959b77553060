"""The trace of one closed-loop run: its columns (with units) and the :class:`Trace` table."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from modelgen.contract import PHASES

Array = npt.NDArray[np.float64]


AX = ("x", "y", "z")


_POSE = ("x", "y", "z", "roll", "pitch", "yaw")


TRACE_COLUMNS: tuple[tuple[str, str], ...] = (
    ("t", "s: time of the control instant"),
    ("f_I", "N: tracked internal force (controller diag f_I, from the sensors)"),
    ("f_d", "N: desired internal force"),
    ("K", "N/m: mean of K1 and K2"),
    ("K1", "N/m: reported stiffness of arm 1 on the squeeze axis"),
    ("K2", "N/m: reported stiffness of arm 2"),
    ("Fhat1", "N: WNN output of arm 1"),
    ("Fhat2", "N: WNN output of arm 2"),
    ("lyap", "1/s: margin of the paper's Lyapunov condition, the smaller of lyap1 and lyap2 "
             "(> 0: it holds; 0 without a WNN)"),
    ("f_true", "N: true squeeze, mean of the two normal contact forces"),
    ("N1", "N: true normal force of tool 1"),
    ("N2", "N: true normal force of tool 2"),
    ("pen1", "m: penetration of tool 1"),
    ("pen2", "m: penetration of tool 2"),
    ("width", "m: true object width"),
    ("e1_y", "m: manipulator-level offset e_1 on the squeeze axis"),
    ("e2_y", "m: offset e_2 on the squeeze axis"),
    ("contact1", "1 when the controller sees tool 1 in contact"),
    ("contact2", "1 when the controller sees tool 2 in contact"),
    ("status", "controller status (0 ok, > 0 warning, < 0 fault)"),
    ("push_z", "N: disturbance force along +Z on the object"),
    ("released", "1 once the support has let the object go"),
    *((f"obj_{a}", "m|rad: true object pose") for a in _POSE),
    *((f"des_{a}", "m|rad: desired object pose x_od") for a in _POSE),
    *((f"cmd_{a}", "m|rad: commanded object pose x_om (HIC)") for a in _POSE),
    *((f"fe_{a}", "N|N m: external wrench estimate f_e") for a in ("fx", "fy", "fz", "tx", "ty",
                                                                     "tz")),
    *((f"tool1_{a}", "m: true tool point 1") for a in AX),
    *((f"tool2_{a}", "m: true tool point 2") for a in AX),
    *((f"cmdtool1_{a}", "m: commanded tool point 1") for a in AX),
    *((f"cmdtool2_{a}", "m: commanded tool point 2") for a in AX),
    ("flags", "NNVSIC_FLAG_* bits of the cycle (1 command limited, 2/4 joint limit arm 1/2, "
              "8/16 tracking arm 1/2, 32 taring)"),
    ("track_err1", "m: measured tool point 1 to its commanded point (the controller's)"),
    ("track_err2", "m: the same for tool 2"),
    ("sat_joint1", "first joint of arm 1 (0-based, q order) whose command sits at its limit, "
                   "-1 none"),
    ("sat_joint2", "the same for arm 2"),
    ("phase", "the lifecycle's NNVSIC_PHASE_* of the cycle (0 idle, 1 tare, 2 approach, "
              "3 squeeze, 4 hold, 5 release, 6 retreat, 7 fault); trace.csv holds its name"),
)
"""The scene-independent columns of ``trace.csv``: name and "unit: meaning". The joint
columns of :func:`joint_columns` follow them."""


def joint_columns(n1: int, n2: int) -> tuple[tuple[str, str], ...]:
    """The joint columns of ``trace.csv`` after :data:`TRACE_COLUMNS`, for arms of n1, n2 joints.

    ``q1_j``, ``q2_j``: measured joints as the controller read them; ``qcmd1_j``, ``qcmd2_j``:
    the commands it returned (rad|m; j 0-based in Pinocchio's depth-first q order, the order
    of ``q_rest``).
    """
    return (*((f"q1_{j}", "rad|m: measured joint j of arm 1") for j in range(n1)),
            *((f"q2_{j}", "rad|m: measured joint j of arm 2") for j in range(n2)),
            *((f"qcmd1_{j}", "rad|m: joint command j of arm 1") for j in range(n1)),
            *((f"qcmd2_{j}", "rad|m: joint command j of arm 2") for j in range(n2)))


_COL = {name: k for k, (name, _) in enumerate(TRACE_COLUMNS)}


@dataclass
class Trace:
    """The sampled run: one row per control instant, columns :data:`TRACE_COLUMNS`.

    Attributes
    ----------
    data : ndarray, shape (n, len(TRACE_COLUMNS))
        The samples.
    joints : ndarray, shape (n, 2 (n1 + n2)), or None
        The joint columns (:func:`joint_columns`), when the run recorded them.
    n1 : int
        Joints of arm 1 (how ``joints`` splits; 0 without joints).
    """

    data: Array
    joints: Array | None = None
    n1: int = 0

    @classmethod
    def from_rows(cls, rows: Array, n1: int) -> Trace:
        """Split rows of the base columns, then the joint columns, as the compiled loop writes."""
        n_base = len(TRACE_COLUMNS)
        if rows.shape[1] == n_base:
            return cls(np.ascontiguousarray(rows))
        return cls(np.ascontiguousarray(rows[:, :n_base]),
                   np.ascontiguousarray(rows[:, n_base:]), n1)

    def joint_names(self) -> tuple[str, ...]:
        """Names of the joint columns (empty without them)."""
        if self.joints is None:
            return ()
        n2 = self.joints.shape[1] // 2 - self.n1
        return tuple(name for name, _ in joint_columns(self.n1, n2))

    def __getitem__(self, name: str) -> Array:
        """Column ``name`` (n,), a base column or a joint column."""
        if name in _COL:
            return self.data[:, _COL[name]]
        names = self.joint_names()
        if self.joints is None or name not in names:
            raise KeyError(name)
        return self.joints[:, names.index(name)]

    def columns(self, prefix: str, names: Sequence[str]) -> Array:
        """Columns ``prefix + name`` side by side, (n, len(names))."""
        return np.stack([self[prefix + n] for n in names], axis=1)

    def decimate(self, every: int) -> Trace:
        """Every ``every``-th sample (for light plots)."""
        step = max(1, every)
        return Trace(self.data[::step].copy(),
                     None if self.joints is None else self.joints[::step].copy(), self.n1)

    def to_csv(self, path: Path) -> None:
        """Write the trace as CSV with a header row of the column names (joints last)."""
        rows = self.data if self.joints is None else np.hstack([self.data, self.joints])
        with path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([name for name, _ in TRACE_COLUMNS] + list(self.joint_names()))
            ph = _COL["phase"]
            for row in rows:
                cells = [f"{x:.9g}" for x in row]
                cells[ph] = PHASES[int(row[ph])].lower()
                w.writerow(cells)
