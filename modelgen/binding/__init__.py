"""Python binding of the compiled C library: ``Controller`` over ``nnvsic_init``/``nnvsic_step``.

``Controller.from_config(path=None, method="nnvsic")`` loads the library of the default scene
(``build/libnnvsic.so`` of a checkout, from ``make build``); for another config, or in an
installed package, it generates and compiles that scene's library once into
``<cache>/scenes/<digest>/`` (:func:`modelgen.resources.cache_dir`).
``.step(q1, q2, w1, w2, xod, dxod, ddxod)`` runs one cycle (docs/runtime.md) and returns a
:class:`modelgen.reference.controller.StepResult`; ``.reset()`` starts over.
"""

from __future__ import annotations

import ctypes
import fcntl
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from modelgen.binding.compiled import METHOD_INDEX, CompiledModel, build_library
from modelgen.binding.mirror import check_mirror
from modelgen.config import SceneConfig, load_config
from modelgen.contract import COMMANDS, PHASE_NAMES, STATUS, STATUS_NAMES, StepResult
from modelgen.cycle_layout import (
    FT_FIELDS,
    LIFECYCLE_FIELDS,
    SAFETY_FIELDS,
    CycleLayout,
    RuntimeParams,
    check_params,
    controller_start,
)
from modelgen.errors import NnvsicError
from modelgen.resources import cache_dir, default_library, resource
from modelgen.robots import ArmModel, build_scene

Array = npt.NDArray[np.float64]
__all__ = ["Controller", "StepResult", "check_mirrors", "fill_params", "library_for"]

def _structs(n1: int, n2: int, n_params: int, n_diag: int, real: Any = ctypes.c_double
             ) -> tuple[type, type, type, type]:
    """The ctypes mirrors of nnvsic_safety, nnvsic_params, input and output.

    ``real`` is ``nnvsic_real`` (``c_float`` mirrors a float32 build, for :func:`check_mirrors`;
    the binding itself loads double builds). Held to the headers field by field by
    :func:`check_mirrors`.
    """
    _real = real

    def _arr(n: int) -> type[ctypes.Array[Any]]:
        return real * n

    class Sensor(ctypes.Structure):
        _fields_ = [("R_ts", _arr(9)), ("p_ts", _arr(3)), ("sign", _real),
                    ("payload_mass", _real), ("payload_com", _arr(3))]

    class Ft(ctypes.Structure):
        _fields_ = [("cutoff_hz", _real), ("tare_cycles", ctypes.c_int32),
                    ("tare_at_reset", ctypes.c_int32), ("tare_max", _real)]

    class Safety(ctypes.Structure):
        _fields_ = [("q_lower1", _arr(n1)), ("q_upper1", _arr(n1)), ("q_lower2", _arr(n2)),
                    ("q_upper2", _arr(n2)),
                    *((name, _real) for name in SAFETY_FIELDS[4:-1]),
                    ("stale_cycles", ctypes.c_int32)]

    class Lifecycle(ctypes.Structure):
        _fields_ = [(name, _real) for name in LIFECYCLE_FIELDS]

    class Params(ctypes.Structure):
        _fields_ = [("cycle", _arr(n_params)), ("x_o0", _arr(6)), ("vsic_K0", _real),
                    ("sensor", Sensor * 2), ("safety", Safety), ("ft", Ft),
                    ("lifecycle", Lifecycle)]

    class Input(ctypes.Structure):
        _fields_ = [("q1", _arr(n1)), ("q2", _arr(n2)), ("w1", _arr(6)), ("w2", _arr(6)),
                    ("seq1", ctypes.c_uint32), ("seq2", ctypes.c_uint32), ("xod", _arr(6)),
                    ("dxod", _arr(6)), ("ddxod", _arr(6))]

    class Output(ctypes.Structure):
        _fields_ = [("q_cmd1", _arr(n1)), ("q_cmd2", _arr(n2)), ("diag", _arr(n_diag)),
                    ("have_command", ctypes.c_int32), ("status", ctypes.c_int32),
                    ("flags", ctypes.c_uint32), ("sat_joint", ctypes.c_int32 * 2),
                    ("track_err", _arr(2)), ("ft1", _arr(6)), ("ft2", _arr(6)),
                    ("phase", ctypes.c_int32)]

    return Safety, Params, Input, Output


def check_mirrors(gen_dir: Path, lib_path: Path, precision: str = "double",
                  include: Path | None = None) -> None:
    """Hold :func:`_structs` to the headers of ``gen_dir`` and the runtime, field by field.

    The mirrors take their sizes from the library at ``lib_path`` (joints, params, diag);
    ``precision`` is ``double`` or ``float32`` (the build's ``nnvsic_real``); ``include`` is
    the runtime's header folder (default: the package's ``runtime/include``). See
    :mod:`modelgen.binding.mirror`.

    Raises
    ------
    NnvsicError
        One line naming the struct and the field that differ.
    """
    model = CompiledModel(lib_path)
    f32 = precision == "float32"
    _, params_t, input_t, output_t = _structs(
        *model.nq, model.params_size, model.diag_size,
        ctypes.c_float if f32 else ctypes.c_double)
    include = include or resource("runtime", "include")
    check_mirror({"nnvsic_params": params_t, "nnvsic_input": input_t,
                  "nnvsic_output": output_t},
                 sorted(include.glob("*.h")), include_dirs=(include, gen_dir),
                 includes=("nnvsic.h",),
                 defines=("-DNNVSIC_FLOAT32", "-Dcasadi_real=float") if f32 else ())


def fill_params(c_params: ctypes.Structure, rt: RuntimeParams) -> None:
    """Write every value of ``rt`` into an ``nnvsic_params`` mirror (no check)."""
    q: Any = c_params
    q.cycle[:] = np.asarray(rt.cycle, dtype=float).tolist()
    q.x_o0[:] = np.asarray(rt.x_o0, dtype=float).tolist()
    q.vsic_K0 = float(rt.vsic_k0)
    for k, (rot, pos, sign) in enumerate(rt.sensors):
        q.sensor[k].R_ts[:] = np.asarray(rot, dtype=float).tolist()
        q.sensor[k].p_ts[:] = np.asarray(pos, dtype=float).tolist()
        q.sensor[k].sign = float(sign)
        q.sensor[k].payload_mass = float(rt.payloads[k][0])
        q.sensor[k].payload_com[:] = np.asarray(rt.payloads[k][1], dtype=float).tolist()
    for name in FT_FIELDS:
        setting = rt.ft[name]
        setattr(q.ft, name, float(setting) if name in ("cutoff_hz", "tare_max")
                else int(setting))
    for name in LIFECYCLE_FIELDS:
        setattr(q.lifecycle, name, float(rt.lifecycle[name]))
    for name in SAFETY_FIELDS:
        value = rt.safety[name]
        if isinstance(value, np.ndarray):
            getattr(q.safety, name)[:] = value.tolist()
        elif name == "stale_cycles":
            setattr(q.safety, name, int(value))
        else:
            setattr(q.safety, name, float(value))


def library_for(cfg: SceneConfig) -> Path:
    """The compiled library of ``cfg``'s scene, generating and building it when needed.

    In a checkout the default scene's library is ``build/libnnvsic.so`` (``make build``). Any
    other scene, and every scene of an installed package, is generated into
    ``<cache>/scenes/<digest>/generated`` (rewritten when the generator's output changed) and
    compiled next to it by make, which rebuilds only what changed. ``<cache>`` is
    :func:`modelgen.resources.cache_dir`; a lock file there serialises processes that build
    the same scene at once (the campaign's workers).
    """
    default = default_library()
    if default is not None and default.is_file() and CompiledModel(default).digest == cfg.digest:
        return default
    from modelgen.export.generate import generate_command, render_tree, write_tree

    root = cache_dir() / "scenes" / cfg.digest[:16]
    root.mkdir(parents=True, exist_ok=True)
    with open(root / "lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        # Rendered every time (about a second): a cached tree from an older generator is
        # rewritten, and make rebuilds what changed.
        write_tree(render_tree(cfg, command=generate_command(cfg)), root / "generated")
        lib = build_library(root / "generated", root / "build")
        check_mirrors(root / "generated", lib)  # a hash once it passed
        return lib


class Controller:
    """The C controller of a scene (``nnvsic_ctx`` and ``nnvsic_params`` owned here).

    Attributes
    ----------
    cfg, arms, layout
        The scene, its arm models and the cycle's layouts.
    c_params
        A mirror of the ``nnvsic_params`` the context runs on. The context holds its own
        validated copy: edit ``c_params`` (``c_params.safety``, ``c_params.sensor``...), then
        call :meth:`apply_params`, which hands it to ``nnvsic_set_params``; assigning
        :attr:`params` does both for the params vector.

    Raises
    ------
    NnvsicError
        When the scene's parameters are out of range (NNVSIC_E_PARAMS of ``nnvsic_init``).
    """

    def __init__(self, cfg: SceneConfig, arms: tuple[ArmModel, ArmModel],
                 method: str = "nnvsic", lib_path: Path | None = None) -> None:
        self.layout: CycleLayout
        self.layout, rt, why = controller_start(cfg, arms, method)
        self.cfg = cfg
        self.arms = arms
        self.method = method
        self.model = CompiledModel(lib_path or library_for(cfg))
        self.model.check_digest(cfg)
        self.model.require_method(method)
        lib = self.model.lib
        lay = self.layout
        safety_t, params_t, input_t, output_t = _structs(lay.n1, lay.n2, lay.params.size,
                                                         lay.diag.size)
        sizes = [ctypes.c_int32() for _ in range(4)]
        lib.nnvsic_struct_sizes(*(ctypes.byref(x) for x in sizes))
        mirror = (ctypes.sizeof(params_t), ctypes.sizeof(input_t), ctypes.sizeof(output_t))
        if tuple(int(x.value) for x in sizes[1:]) != mirror:
            raise NnvsicError(f"{self.model.path}: struct sizes {[x.value for x in sizes]} "
                              f"differ from the binding's {mirror}")
        self.ctx_size = int(sizes[0].value)
        """sizeof(nnvsic_ctx) of the library (bytes)."""
        self._ctx = (ctypes.c_double * (self.ctx_size // 8 + 1))()
        self.c_params = params_t()
        self._in = input_t()
        self._out = output_t()
        fill_params(self.c_params, rt)
        lib.nnvsic_init.argtypes = [ctypes.c_void_p, ctypes.POINTER(params_t), ctypes.c_int]
        lib.nnvsic_init.restype = ctypes.c_int
        lib.nnvsic_step.argtypes = [ctypes.c_void_p, ctypes.POINTER(input_t),
                                    ctypes.POINTER(output_t)]
        lib.nnvsic_step.restype = ctypes.c_int
        lib.nnvsic_reset.argtypes = [ctypes.c_void_p]
        lib.nnvsic_reset.restype = ctypes.c_int
        lib.nnvsic_state.argtypes = [ctypes.c_void_p]
        lib.nnvsic_state.restype = ctypes.POINTER(ctypes.c_double)
        lib.nnvsic_set_state.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double)]
        lib.nnvsic_set_state.restype = ctypes.c_int
        lib.nnvsic_tare.argtypes = [ctypes.c_void_p]
        lib.nnvsic_tare.restype = ctypes.c_int
        lib.nnvsic_ft_bias.argtypes = [ctypes.c_void_p, ctypes.c_int,
                                       ctypes.POINTER(ctypes.c_double)]
        lib.nnvsic_ft_bias.restype = ctypes.c_int
        lib.nnvsic_set_params.argtypes = [ctypes.c_void_p, ctypes.POINTER(params_t)]
        lib.nnvsic_set_params.restype = ctypes.c_int
        lib.nnvsic_get_params.argtypes = [ctypes.c_void_p]
        lib.nnvsic_get_params.restype = ctypes.POINTER(params_t)
        lib.nnvsic_command.argtypes = [ctypes.c_void_p, ctypes.c_int]
        lib.nnvsic_command.restype = ctypes.c_int
        lib.nnvsic_phase.argtypes = [ctypes.c_void_p]
        lib.nnvsic_phase.restype = ctypes.c_int
        self._seq = 0
        status = lib.nnvsic_init(self._ctx, ctypes.byref(self.c_params), METHOD_INDEX[method])
        if status != 0:
            raise NnvsicError(f"nnvsic_init failed: {self.model.status_name(status)}"
                              + (f": {why}" if why else ""))

    @classmethod
    def from_config(cls, path: str | Path | None = None, method: str = "nnvsic") -> Controller:
        """The controller of the scene in ``path`` (default: the 9-DOF scene)."""
        cfg = load_config(path)
        return cls(cfg, build_scene(cfg), method)

    @property
    def params(self) -> Array:
        """The cycle's params vector (a copy; assign a whole vector to change it)."""
        return np.array(self.c_params.cycle[:], dtype=float)

    @params.setter
    def params(self, value: npt.ArrayLike) -> None:
        v = np.asarray(value, dtype=float).reshape(-1)
        if v.size != self.layout.params.size:
            raise ValueError(f"params must have {self.layout.params.size} values, got {v.size}")
        self.c_params.cycle[:] = v.tolist()
        self.apply_params()  # on a refusal c_params is put back to the running params

    def _why(self, p: ctypes.Structure) -> str:
        """': <the first parameter out of range>' by the Python check of the same table."""
        why = check_params(self.layout, self.runtime_of(p))
        return f": {why}" if why else ""

    def runtime_of(self, p: ctypes.Structure) -> RuntimeParams:
        """The values of an ``nnvsic_params`` mirror as :class:`RuntimeParams`."""
        q: Any = p
        sensors = [(np.array(s.R_ts[:]), np.array(s.p_ts[:]), float(s.sign)) for s in q.sensor]
        safety: dict[str, Array | float | int] = {}
        for name in SAFETY_FIELDS:
            value = getattr(q.safety, name)
            safety[name] = (int(value) if name == "stale_cycles" else
                            float(value) if isinstance(value, float) else np.array(value[:]))
        payloads = [(float(s.payload_mass), np.array(s.payload_com[:])) for s in q.sensor]
        ft: dict[str, float | int] = {"cutoff_hz": float(q.ft.cutoff_hz),
                                      "tare_cycles": int(q.ft.tare_cycles),
                                      "tare_at_reset": int(q.ft.tare_at_reset),
                                      "tare_max": float(q.ft.tare_max)}
        lifecycle = {name: float(getattr(q.lifecycle, name)) for name in LIFECYCLE_FIELDS}
        return RuntimeParams(cycle=np.array(q.cycle[:]), x_o0=np.array(q.x_o0[:]),
                             vsic_k0=float(q.vsic_K0), sensors=(sensors[0], sensors[1]),
                             safety=safety, payloads=(payloads[0], payloads[1]), ft=ft,
                             lifecycle=lifecycle)

    def apply_params(self) -> None:
        """Hand :attr:`c_params` to ``nnvsic_set_params``: effective at the next step.

        Raises
        ------
        NnvsicError
            With the first parameter out of range; the context keeps its previous parameters,
            and ``c_params`` is put back to them.
        """
        lib = self.model.lib
        status = lib.nnvsic_set_params(self._ctx, ctypes.byref(self.c_params))
        if status != 0:
            why = self._why(self.c_params)
            ctypes.memmove(ctypes.byref(self.c_params), lib.nnvsic_get_params(self._ctx),
                           ctypes.sizeof(self.c_params))
            raise NnvsicError(f"nnvsic_set_params: {self.model.status_name(status)}{why}")

    @property
    def params_address(self) -> int:
        """Address of the ``nnvsic_params`` the context runs on (for the compiled loop)."""
        return ctypes.addressof(self.model.lib.nnvsic_get_params(self._ctx).contents)

    @property
    def state(self) -> Array:
        """The controller state (a copy, NNVSIC_STATE_* layout)."""
        ptr = self.model.lib.nnvsic_state(self._ctx)
        return np.ctypeslib.as_array(ptr, shape=(self.layout.state.size,)).copy()

    @state.setter
    def state(self, value: npt.ArrayLike) -> None:
        v = np.ascontiguousarray(value, dtype=np.float64).reshape(self.layout.state.size)
        status = self.model.lib.nnvsic_set_state(
            self._ctx, v.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        if status != 0:
            raise NnvsicError(f"nnvsic_set_state: {STATUS_NAMES.get(status, status)}")

    def reset(self) -> None:
        """``nnvsic_reset``: back to the initial state, latched fault cleared."""
        self._seq = 0
        status = self.model.lib.nnvsic_reset(self._ctx)
        if status != 0:
            raise NnvsicError(f"nnvsic_reset: {STATUS_NAMES.get(status, status)}")

    def tare(self) -> None:
        """``nnvsic_tare``: in IDLE, a tare window at rest (phase TARE, then IDLE).

        Raises
        ------
        NnvsicError
            When tare is off (``[ft] tare_cycles`` 0) or the phase is not IDLE.
        """
        status = self.model.lib.nnvsic_tare(self._ctx)
        if status != 0:
            raise NnvsicError(f"nnvsic_tare: {STATUS_NAMES.get(status, status)} (tare is off "
                              "when [ft] tare_cycles is 0; it runs in IDLE only)")

    def command(self, cmd: str | int) -> int:
        """``nnvsic_command``: ``"grasp"``, ``"release"``, ``"tare"`` or ``"clear"``.

        ``cmd`` may also be the ``NNVSIC_CMD_*`` value. Returns the status: 0, or
        ``NNVSIC_E_PHASE`` (-12: the phase does not allow it, nothing changed).

        Raises
        ------
        NnvsicError
            For an unknown command (NNVSIC_E_ARG), or ``"tare"`` with tare off.
        """
        code = COMMANDS[cmd] if isinstance(cmd, str) else int(cmd)
        status = int(self.model.lib.nnvsic_command(self._ctx, code))
        if status not in (0, STATUS["NNVSIC_E_PHASE"]):
            raise NnvsicError(f"nnvsic_command({cmd}): {STATUS_NAMES.get(status, status)}")
        return status

    @property
    def phase(self) -> int:
        """``nnvsic_phase``: the phase the next step runs in (``NNVSIC_PHASE_*``)."""
        return int(self.model.lib.nnvsic_phase(self._ctx))

    @property
    def phase_name(self) -> str:
        """The name of :attr:`phase` (``"NNVSIC_PHASE_IDLE"``, ...)."""
        return PHASE_NAMES[self.phase]

    def ft_bias(self, arm: int) -> Array:
        """``nnvsic_ft_bias``: the bias of sensor ``arm`` (1 or 2) in its frame, (6,) N, N m."""
        out = np.zeros(6)
        status = self.model.lib.nnvsic_ft_bias(
            self._ctx, int(arm) - 1, out.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        if status != 0:
            raise NnvsicError(f"nnvsic_ft_bias: arm must be 1 or 2, got {arm}")
        return out

    def step(self, q1: npt.ArrayLike, q2: npt.ArrayLike, w1: npt.ArrayLike, w2: npt.ArrayLike,
             xod: npt.ArrayLike, dxod: npt.ArrayLike, ddxod: npt.ArrayLike,
             seq1: int | None = None, seq2: int | None = None) -> StepResult:
        """One control cycle (``nnvsic_step``) with raw sensor wrenches.

        ``seq1``/``seq2`` are the sensors' sequence numbers (the watchdog's input); None counts
        up by itself, one per call.
        """
        lay = self.layout
        if seq1 is None or seq2 is None:
            self._seq += 1
        inp = self._in
        for name, value, n in (("q1", q1, lay.n1), ("q2", q2, lay.n2), ("w1", w1, 6),
                               ("w2", w2, 6), ("xod", xod, 6), ("dxod", dxod, 6),
                               ("ddxod", ddxod, 6)):
            v = np.asarray(value, dtype=float).reshape(-1)
            if v.size != n:
                raise ValueError(f"{name} must have {n} values, got {v.size}")
            getattr(inp, name)[:] = v.tolist()
        inp.seq1 = (self._seq if seq1 is None else int(seq1)) & 0xFFFFFFFF
        inp.seq2 = (self._seq if seq2 is None else int(seq2)) & 0xFFFFFFFF
        status = int(self.model.lib.nnvsic_step(self._ctx, ctypes.byref(inp),
                                                ctypes.byref(self._out)))
        out = self._out
        return StepResult(
            q_cmd1=np.array(out.q_cmd1[:], dtype=float),
            q_cmd2=np.array(out.q_cmd2[:], dtype=float), status=status,
            status_name=STATUS_NAMES.get(status) or self.model.status_name(status),
            diag=lay.diag.unpack_scalars(np.array(out.diag[:], dtype=float)),
            have_command=bool(out.have_command), flags=int(out.flags),
            sat_joint=(int(out.sat_joint[0]), int(out.sat_joint[1])),
            track_err=np.array(out.track_err[:], dtype=float),
            ft=(np.array(out.ft1[:], dtype=float), np.array(out.ft2[:], dtype=float)),
            phase=int(out.phase), phase_name=PHASE_NAMES.get(int(out.phase), "?"))
