"""ctypes binding of ``libnnvsic.so`` and the build of the library from a generated tree."""

from __future__ import annotations

import ctypes
import os
import subprocess
from pathlib import Path

import numpy as np
import numpy.typing as npt

from modelgen.config import SceneConfig
from modelgen.cycle_layout import METHODS
from modelgen.errors import NnvsicError
from modelgen.resources import default_library, resource

Array = npt.NDArray[np.float64]

_DOUBLE_P = ctypes.POINTER(ctypes.c_double)


def build_library(gen_dir: Path, build_dir: Path, opt: str = "-O2") -> Path:
    """Compile a generated tree with the runtime into ``build_dir``; return the .so path.

    Uses ``runtime/Makefile``, the one place that holds the compiler flags.

    Raises
    ------
    NnvsicError
        When the compiler fails (its output is in the message).
    """
    cmd = ["make", "-s", "-f", str(resource("runtime", "Makefile")), f"GEN_DIR={gen_dir}",
           f"BUILD_DIR={build_dir}", f"OPT={opt}"]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    except FileNotFoundError as exc:
        raise NnvsicError("building the C library needs `make` and a C compiler (cc): "
                          f"{exc.filename} not found") from exc
    if proc.returncode != 0:
        raise NnvsicError(f"building the C library failed: {proc.stderr.strip() or proc.stdout}")
    return build_dir / "libnnvsic.so"


def _ptr(a: Array) -> ctypes._Pointer[ctypes.c_double]:
    return a.ctypes.data_as(_DOUBLE_P)


class _CycleIn(ctypes.Structure):
    _fields_ = [(name, _DOUBLE_P) for name in
                ("q1", "q2", "F1", "F2", "xod", "dxod", "ddxod", "state", "params")]


class _CycleOut(ctypes.Structure):
    _fields_ = [(name, _DOUBLE_P) for name in ("q_cmd1", "q_cmd2", "state_next", "diag")]


METHOD_INDEX = {m: i for i, m in enumerate(METHODS)}
"""C value of each method (NNVSIC_METHOD_* of the generated header, rendered from METHODS)."""


class CompiledModel:
    """The compiled kinematics of a scene, called through ctypes.

    Parameters
    ----------
    path
        Path of a ``libnnvsic.so`` built by :func:`build_library` or ``make build``.
    """

    def __init__(self, path: Path) -> None:
        if not path.is_file():
            raise NnvsicError(f"compiled library not found: {path} (run `make build`)")
        self.path = path
        self.lib = ctypes.CDLL(str(path))
        self.lib.nnvsic_kin_tool_pose.argtypes = [ctypes.c_int] + [_DOUBLE_P] * 4
        self.lib.nnvsic_kin_tool_pose.restype = ctypes.c_int
        self.lib.nnvsic_kin_nq.argtypes = [ctypes.c_int]
        self.lib.nnvsic_kin_nq.restype = ctypes.c_int
        self.lib.nnvsic_model_digest.restype = ctypes.c_char_p
        self.nq = (int(self.lib.nnvsic_kin_nq(1)), int(self.lib.nnvsic_kin_nq(2)))
        self.digest = self.lib.nnvsic_model_digest().decode()
        self.lib.nnvsic_cycle_eval.argtypes = [ctypes.c_int, ctypes.POINTER(_CycleIn),
                                               ctypes.POINTER(_CycleOut)]
        self.lib.nnvsic_cycle_eval.restype = ctypes.c_int
        sizes = [ctypes.c_int() for _ in range(3)]
        self.lib.nnvsic_cycle_sizes(*(ctypes.byref(x) for x in sizes))
        self.state_size, self.params_size, self.diag_size = (int(x.value) for x in sizes)
        self.lib.nnvsic_cycle_has_method.argtypes = [ctypes.c_int]
        self.lib.nnvsic_cycle_has_method.restype = ctypes.c_int
        self.lib.nnvsic_status_name.argtypes = [ctypes.c_int]
        self.lib.nnvsic_status_name.restype = ctypes.c_char_p
        self.methods = tuple(m for m in METHODS
                             if self.lib.nnvsic_cycle_has_method(METHOD_INDEX[m]))
        """The methods this library holds (``nnvsic generate --methods``), in METHODS order."""

    def status_name(self, status: int) -> str:
        """``nnvsic_status_name`` of the library (``NNVSIC_E_METHOD``, ...)."""
        return str(self.lib.nnvsic_status_name(int(status)).decode())

    def require_method(self, method: str) -> None:
        """Fail with one line when ``method`` is unknown or not in this library's build."""
        if method not in METHOD_INDEX:
            raise ValueError(f"method must be one of {', '.join(METHOD_INDEX)}, got '{method}'")
        if method not in self.methods:
            raise NnvsicError(f"{self.path} holds the methods {', '.join(self.methods)} only, "
                              f"not '{method}' (generate with --methods naming it)")

    @classmethod
    def load(cls, path: str | Path | None = None) -> CompiledModel:
        """Load ``path``, else ``$NNVSIC_LIB``, else the checkout's ``build/libnnvsic.so``.

        Raises
        ------
        NnvsicError
            When none is given and the package is installed (no checkout): use
            :func:`modelgen.binding.library_for`, which builds a scene's library on demand.
        """
        chosen = path or os.environ.get("NNVSIC_LIB") or default_library()
        if chosen is None:
            raise NnvsicError("no compiled library given (--lib or $NNVSIC_LIB)")
        return cls(Path(chosen))

    def check_digest(self, cfg: SceneConfig) -> None:
        """Fail when the library was generated from another config or URDF than ``cfg``."""
        if self.digest != cfg.digest:
            raise NnvsicError(f"{self.path} was generated from another scene than "
                              f"{cfg.path.name} (digest {self.digest[:12]} != "
                              f"{cfg.digest[:12]}): pass that scene's library, or none "
                              "(Controller.from_config and `nnvsic poses` build the scene's "
                              "own library)")

    def tool_pose(self, arm: int, q: npt.ArrayLike) -> tuple[Array, Array, Array]:
        """Pose and Jacobian of tool ``arm`` (1 or 2) at ``q``, computed by the C library.

        Returns
        -------
        p : (3,) position of T_i in {W} (m)
        R : (3, 3) orientation of the tool frame in {W}
        J : (6, n) Jacobian [v; w] in {W}
        """
        if arm not in (1, 2):
            raise ValueError(f"arm must be 1 or 2, got {arm}")
        n = self.nq[arm - 1]
        qa = np.ascontiguousarray(q, dtype=np.float64)
        if qa.shape != (n,):
            raise ValueError(f"q must have shape ({n},), got {qa.shape}")
        p = np.zeros(3)
        r = np.zeros(9)
        jac = np.zeros(6 * n)
        status = self.lib.nnvsic_kin_tool_pose(arm, _ptr(qa), _ptr(p), _ptr(r), _ptr(jac))
        if status != 0:
            raise NnvsicError(f"nnvsic_kin_tool_pose returned status {status}")
        return p, r.reshape(3, 3, order="F"), jac.reshape(6, n, order="F")

    def _vec(self, name: str, value: npt.ArrayLike, n: int) -> Array:
        a = np.ascontiguousarray(value, dtype=np.float64).reshape(-1)
        if a.shape != (n,):
            raise ValueError(f"{name} must have {n} values, got {a.size}")
        return a

    def cycle(self, method: str, q1: npt.ArrayLike, q2: npt.ArrayLike, F1: npt.ArrayLike,
              F2: npt.ArrayLike, xod: npt.ArrayLike, dxod: npt.ArrayLike,
              ddxod: npt.ArrayLike, state: npt.ArrayLike, params: npt.ArrayLike
              ) -> tuple[Array, Array, Array, Array]:
        """One control cycle in C (``nnvsic_cycle_eval``); arguments as in docs/cycle.md.

        Returns
        -------
        q_cmd1 : (n1,), q_cmd2 : (n2,), state_next : (state size,), diag : (diag size,)
        """
        self.require_method(method)
        n1, n2 = self.nq
        ins = [self._vec("q1", q1, n1), self._vec("q2", q2, n2), self._vec("F1", F1, 6),
               self._vec("F2", F2, 6), self._vec("xod", xod, 6), self._vec("dxod", dxod, 6),
               self._vec("ddxod", ddxod, 6), self._vec("state", state, self.state_size),
               self._vec("params", params, self.params_size)]
        outs = [np.zeros(n1), np.zeros(n2), np.zeros(self.state_size), np.zeros(self.diag_size)]
        c_in = _CycleIn(*(_ptr(a) for a in ins))
        c_out = _CycleOut(*(_ptr(a) for a in outs))
        status = self.lib.nnvsic_cycle_eval(METHOD_INDEX[method], ctypes.byref(c_in),
                                            ctypes.byref(c_out))
        if status != 0:
            raise NnvsicError(f"nnvsic_cycle_eval returned {self.status_name(status)}")
        return outs[0], outs[1], outs[2], outs[3]
