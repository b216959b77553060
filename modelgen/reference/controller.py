"""The runtime's ``nnvsic_step`` (docs/runtime.md) in Python, over the reference cycle.

``ReferenceController`` has the API of :class:`modelgen.binding.Controller` (the C library),
so the simulator runs either backend; the safety layer here follows docs/runtime.md step by
step, like ``runtime/src/nnvsic.c``.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.config import SceneConfig, load_config
from modelgen.contract import (
    COMMANDS,
    FLAGS,
    PHASE,
    PHASE_NAMES,
    STATUS,
    STATUS_NAMES,
    StepResult,
)
from modelgen.cycle_layout import (
    CycleLayout,
    RuntimeParams,
    check_params,
    controller_start,
    reset_state,
)
from modelgen.errors import NnvsicError
from modelgen.param_ranges import INT32_MAX  # where the stale counters saturate (int32_t)
from modelgen.reference.cycle import ReferenceCycle, ik_command
from modelgen.reference.frontend import lowpass_gain
from modelgen.reference.frontend import reset_state as ft_reset_state
from modelgen.reference.kinematics import ToolKinematics
from modelgen.reference.sensor import sensor_to_world
from modelgen.robots import ArmModel, build_scene

Array = npt.NDArray[np.float64]

STEPS_MAX = 2**30
"""``NNVSIC_LIFECYCLE_STEPS_MAX``: the most cycles of the f_d ramp or of the approach."""


def whole_cycles(x: float) -> int:
    """``round(x)``, at least 1 and at most :data:`STEPS_MAX` (``whole_cycles`` in C)."""
    if not x >= 1.5:
        return 1
    if x >= STEPS_MAX:
        return STEPS_MAX
    return int(x + 0.5)


SIDES = (1.0, -1.0)
"""sigma_i: the inward grasp normal of arm i is sigma_i y_O."""


@dataclass
class _Latch:
    s: float = 0.0
    p0: list[Array] = field(default_factory=list)
    n: list[Array] = field(default_factory=list)
    rot: list[Array] = field(default_factory=list)


class ReferenceController:
    """Python twin of the C runtime (``nnvsic_init``/``nnvsic_step``/``nnvsic_reset``).

    Parameters
    ----------
    cfg, arms
        The scene and its arm models.
    method
        ``"cic"``, ``"vdic"``, ``"vsic"`` or ``"nnvsic"``.

    Attributes
    ----------
    params
        The cycle's params vector (a copy; assign a whole vector to tune). Like
        ``nnvsic_set_params``, an assignment is checked against
        :data:`modelgen.param_ranges.RANGES` first and refused whole (NnvsicError, one line)
        when a value is out of range: the controller never steps on an unsafe parameter.
    runtime
        Every runtime parameter (sensors, safety), as ``nnvsic_default_params`` (a copy;
        assign a whole :class:`RuntimeParams` to change it, checked the same way).

    Raises
    ------
    NnvsicError
        When the scene's parameters are out of range (``nnvsic_init``'s NNVSIC_E_PARAMS).
    """

    def __init__(self, cfg: SceneConfig, arms: tuple[ArmModel, ArmModel],
                 method: str = "nnvsic") -> None:
        self.layout: CycleLayout
        self.layout, rt, why = controller_start(cfg, arms, method)
        self.cfg = cfg
        self.arms = arms
        self.method = method
        if why:
            raise NnvsicError(f"nnvsic_init: {why}")
        self._runtime: RuntimeParams = copy.deepcopy(rt)
        self._params: Array = rt.cycle.copy()
        self._cycle = ReferenceCycle(cfg, arms, method)
        self._kin = (ToolKinematics(arms[0]), ToolKinematics(arms[1]))
        self.reset()

    @classmethod
    def from_config(cls, path: str | Path | None = None,
                    method: str = "nnvsic") -> ReferenceController:
        """Controller of the scene in ``path`` (default: the 9-DOF scene)."""
        cfg = load_config(path)
        return cls(cfg, build_scene(cfg), method)

    @property
    def params(self) -> Array:
        """The cycle's params vector (a copy)."""
        return self._params.copy()

    @params.setter
    def params(self, value: npt.ArrayLike) -> None:
        v = np.array(value, dtype=float).reshape(-1)
        if v.size != self.layout.params.size:
            raise ValueError(f"params must have {self.layout.params.size} values, got {v.size}")
        why = check_params(self.layout, self._runtime, v)
        if why:
            raise NnvsicError(f"nnvsic_set_params: {why}")
        self._params = v

    @property
    def runtime(self) -> RuntimeParams:
        """Every runtime parameter but the params vector (a copy)."""
        return copy.deepcopy(self._runtime)

    @runtime.setter
    def runtime(self, value: RuntimeParams) -> None:
        why = check_params(self.layout, value, self._params)
        if why:
            raise NnvsicError(f"nnvsic_set_params: {why}")
        self._runtime = copy.deepcopy(value)

    def _lifecycle_rest(self) -> None:
        """The state of a fresh grasp (``lifecycle_rest`` of runtime/src/nnvsic.c)."""
        lay = self.layout
        self.state = reset_state(lay, self._runtime.x_o0,
                                 self._params[lay.params.slice("nnvsic_theta0")],
                                 self._runtime.vsic_k0)
        self._x_frozen = np.array(self._runtime.x_o0, dtype=float).copy()
        self._ramp_k = 0
        self._gap_k = STEPS_MAX  # clamped to the stand-off's cycles
        self._track_over = [0, 0]

    def reset(self) -> None:
        """Back to the initial state (docs/runtime.md, ``nnvsic_reset``): phase IDLE."""
        lay = self.layout
        self._lifecycle_rest()
        self._last_cmd = [self._params[lay.params.slice("arm1_q_rest")].copy(),
                          self._params[lay.params.slice("arm2_q_rest")].copy()]
        self._diag = lay.diag.zeros()
        self._have_command = False
        self._last_seq = [0, 0]
        self._stale = [0, 0]
        self._seen_seq = False
        self._latch: _Latch | None = None
        self._auto_seq = 0
        self.cycles = self.faults = self.warnings = 0
        ft = self._runtime.ft
        self._ft = [ft_reset_state(int(ft["tare_cycles"]), False) for _ in range(2)]
        # the reset's window waits for the arms to be still
        self._tare_wait = bool(ft["tare_at_reset"]) and int(ft["tare_cycles"]) >= 1
        self._tare_next = PHASE["IDLE"]
        self._phase = PHASE["IDLE"]

    @property
    def phase(self) -> int:
        """``nnvsic_phase``: the phase the next step runs in (``NNVSIC_PHASE_*``)."""
        return self._phase

    @property
    def phase_name(self) -> str:
        """The name of :attr:`phase`."""
        return PHASE_NAMES[self._phase]

    def _tare_pending(self) -> bool:
        return self._tare_wait or any(s.tare_left > 0 for s in self._ft)

    def _enter_tare(self, nxt: int) -> None:
        if not self._tare_pending():
            self._tare_wait = True
        self._tare_next = nxt
        self._phase = PHASE["TARE"]

    def command(self, cmd: str | int) -> int:
        """``nnvsic_command``: ``"grasp"``, ``"release"``, ``"tare"`` or ``"clear"``.

        ``cmd`` may also be the ``NNVSIC_CMD_*`` value. Returns 0, or ``NNVSIC_E_PHASE`` when
        the phase does not allow the command (nothing changed); docs/runtime.md, "Lifecycle".

        Raises
        ------
        NnvsicError
            For an unknown command, or ``"tare"`` with tare off (C: ``NNVSIC_E_ARG``).
        """
        code = COMMANDS.get(cmd, -1) if isinstance(cmd, str) else int(cmd)
        if code not in COMMANDS.values():
            raise NnvsicError(f"nnvsic_command({cmd}): NNVSIC_E_ARG")
        ph = self._phase
        refused = STATUS["NNVSIC_E_PHASE"]
        if code == COMMANDS["grasp"]:
            if ph != PHASE["IDLE"]:
                return refused
            if int(self._runtime.ft["tare_cycles"]) >= 1:
                self._enter_tare(PHASE["APPROACH"])
            else:
                self._phase = PHASE["APPROACH"]
        elif code == COMMANDS["release"]:
            if ph == PHASE["TARE"]:
                self._tare_wait = False
                for s in self._ft:
                    s.tare_left = 0
                self._phase = PHASE["IDLE"]
            elif ph in (PHASE["APPROACH"], PHASE["SQUEEZE"], PHASE["HOLD"]):
                self._phase = PHASE["RELEASE"]
            else:
                return refused
        elif code == COMMANDS["tare"]:
            if int(self._runtime.ft["tare_cycles"]) < 1:
                raise NnvsicError("nnvsic_tare: NNVSIC_E_ARG (tare is off: [ft] tare_cycles "
                                  "is 0)")
            if ph != PHASE["IDLE"]:
                return refused
            self._enter_tare(PHASE["IDLE"])
        else:  # clear
            if ph != PHASE["FAULT"]:
                return refused
            self._latch = None
            self._lifecycle_rest()
            self._phase = PHASE["IDLE"]
        return STATUS["NNVSIC_OK"]

    def tare(self) -> None:
        """``nnvsic_tare``: in IDLE, a tare window at rest (phase TARE, then IDLE).

        Raises
        ------
        NnvsicError
            When tare is off (``[ft] tare_cycles`` 0) or the phase is not IDLE.
        """
        if int(self._runtime.ft["tare_cycles"]) < 1:
            raise NnvsicError("nnvsic_tare: NNVSIC_E_ARG (tare is off: [ft] tare_cycles is 0)")
        if self.command("tare") != 0:
            raise NnvsicError("nnvsic_tare: NNVSIC_E_PHASE (it runs in IDLE only)")

    def ft_bias(self, arm: int) -> Array:
        """``nnvsic_ft_bias``: the bias of sensor ``arm`` (1 or 2) in its frame, (6,)."""
        if arm not in (1, 2):
            raise ValueError(f"arm must be 1 or 2, got {arm}")
        return self._ft[arm - 1].bias.copy()

    # -- docs/runtime.md, step by step -------------------------------------------------------

    def _result(self, status: int, q1: Array, q2: Array, flags: int = 0,
                sat: tuple[int, int] = (-1, -1), track: Array | None = None,
                ft: tuple[Array, Array] | None = None,
                phase: int | None = None) -> StepResult:
        ph = self._phase if phase is None else phase
        if status < 0:
            self.faults += 1
        elif status > 0:
            self.warnings += 1
        return StepResult(q_cmd1=q1.copy(), q_cmd2=q2.copy(), status=status,
                          status_name=STATUS_NAMES[status],
                          diag=self.layout.diag.unpack_scalars(self._diag),
                          have_command=self._have_command, flags=flags, sat_joint=sat,
                          track_err=np.zeros(2) if track is None else track,
                          ft=(self._ft[0].y.copy(), self._ft[1].y.copy()) if ft is None else ft,
                          phase=ph, phase_name=PHASE_NAMES[ph])

    def _fault(self, status: int) -> StepResult:
        return self._result(status, self._last_cmd[0], self._last_cmd[1])

    def _sensor_to_world(self, k: int, w: Array, rot_t: Array) -> Array:
        r_ts, p_ts, sign = self._runtime.sensors[k]
        return sensor_to_world(w, rot_t, r_ts.reshape(3, 3, order="F"), p_ts, sign)

    def _limit(self, jac: Array, q_cmd: Array, q_ref: Array) -> tuple[Array, bool]:
        """Step 8 for one arm; ``jac`` is the Jacobian (6, n) of the measured q."""
        sf = self._runtime.safety
        dt = float(self._params[self.layout.params.offsets["scene_dt"]])
        dq_max = float(sf["qd_max"]) * dt
        d = q_cmd - q_ref
        acted = bool(np.any(np.abs(d) > dq_max))
        d = np.clip(d, -dq_max, dq_max)
        lim = float(sf["v_tool_max"]) * dt
        dp = float(np.linalg.norm(jac[0:3] @ d))
        if dp > lim:
            d = (lim / dp) * d
            acted = True
        return q_ref + d, acted

    def _limit_both(self, q_cmd: list[Array], q_meas: list[Array],
                    jacs: list[Array]) -> tuple[list[Array], int]:
        refs = self._last_cmd if self._have_command else q_meas
        out = []
        acted = False
        for k in range(2):
            q, a = self._limit(jacs[k], q_cmd[k], refs[k])
            out.append(q)
            acted = acted or a
        return out, STATUS["NNVSIC_W_CMD_LIMITED"] if acted else STATUS["NNVSIC_OK"]

    def _retreat(self, q_meas: list[Array], jacs: list[Array]) -> StepResult:
        assert self._latch is not None
        sf = self._runtime.safety
        latch = self._latch
        dt = float(self._params[self.layout.params.offsets["scene_dt"]])
        latch.s = min(latch.s + float(sf["retreat_speed"]) * dt, float(sf["retreat_distance"]))
        cmds = [ik_command(self._cycle, k + 1, q_meas[k], latch.p0[k] - latch.s * latch.n[k],
                           latch.rot[k], self._params) for k in range(2)]
        cmds, _ = self._limit_both(cmds, q_meas, jacs)
        self._last_cmd = cmds
        self._have_command = True
        res = self._fault(STATUS["NNVSIC_E_FORCE_LIMIT"])
        if latch.s >= float(sf["retreat_distance"]):
            self._phase = PHASE["FAULT"]  # the retreat has ended (reported from the next)
        return res

    def _front_end(self, w: list[Array], poses: list[Any],
                   ft_next: list[Any]) -> tuple[list[Array], list[Array], bool]:
        """Step 5: both sensors through the front-end (``ft_next``), then the wrenches."""
        po = self.layout.params.offsets
        gain = lowpass_gain(float(self._runtime.ft["cutoff_hz"]),
                            float(self._params[po["scene_dt"]]))
        ft_out = []
        aborted = False
        for k in range(2):
            r_ts, _p_ts, sign = self._runtime.sensors[k]
            mass, com = self._runtime.payloads[k]
            rot_ws = poses[k][1] @ r_ts.reshape(3, 3, order="F")
            y, ab = ft_next[k].step(w[k], rot_ws, mass=mass, com=com, sign=sign,
                                    gravity=float(self._params[po["scene_gravity"]]),
                                    gain=gain, tare_max=float(self._runtime.ft["tare_max"]))
            ft_out.append(y)
            aborted = aborted or ab
        forces = [self._sensor_to_world(k, ft_out[k], poses[k][1]) for k in range(2)]
        return ft_out, forces, aborted

    def _lifecycle_cycles(self) -> tuple[int, int]:
        """Cycles of the f_d ramp and of the approach (``whole_cycles`` in C)."""
        lc = self._runtime.lifecycle
        dt = float(self._params[self.layout.params.offsets["scene_dt"]])
        return (whole_cycles(float(lc["ramp_time"]) / dt),
                whole_cycles(float(lc["standoff"]) / (float(lc["approach_speed"]) * dt)))

    def _phase_inputs(self, traj: list[Array]) -> tuple[int, int, Array, list[Array]]:
        """The phase's inputs of the stages (``phase_inputs`` of runtime/src/nnvsic.c).

        Returns the ramp's and the stand-off's steps, the params the stages see and the
        object command (pose, rate, acceleration).
        """
        po = self.layout.params.offsets
        n_ramp, n_gap = self._lifecycle_cycles()
        r, g = min(self._ramp_k, n_ramp), min(self._gap_k, n_gap)
        ph = self._phase
        if ph in (PHASE["IDLE"], PHASE["TARE"]):
            r, g = 0, n_gap
        elif ph == PHASE["APPROACH"]:
            r, g = 0, max(g - 1, 0)
        elif ph == PHASE["SQUEEZE"]:
            g, r = 0, min(r + 1, n_ramp)
        elif ph == PHASE["HOLD"]:
            g, r = 0, n_ramp
        elif ph == PHASE["RELEASE"]:
            if r > 0:
                r -= 1
            else:
                g = min(g + 1, n_gap)
        q = float(r) / float(n_ramp)
        d = float(self._runtime.lifecycle["standoff"]) * (float(g) / float(n_gap))
        cyc = self._params.copy()
        cyc[po["force_f_d"]] = self._params[po["force_f_d"]] * q
        cyc[po["object_r1"] + 1] = self._params[po["object_r1"] + 1] - d
        cyc[po["object_r2"] + 1] = self._params[po["object_r2"] + 1] + d
        if ph == PHASE["HOLD"]:
            obj = traj
        else:
            obj = [self._x_frozen.copy(), np.zeros(6), np.zeros(6)]
        return r, g, cyc, obj

    def _rest_command(self, q_meas: list[Array], jacs: list[Array]
                      ) -> tuple[list[Array], bool, bool]:
        """IDLE, TARE: q_rest through the limits; (command, a limit acted, it moved)."""
        lay = self.layout
        rest = [np.minimum(np.maximum(self._params[lay.params.slice(f"arm{k}_q_rest")],
                                      self._params[lay.params.slice(f"ik_q_lo{k}")]),
                           self._params[lay.params.slice(f"ik_q_hi{k}")]) for k in (1, 2)]
        refs = self._last_cmd if self._have_command else q_meas
        cmds, limited = self._limit_both(rest, q_meas, jacs)
        moved = any(bool(np.any(cmds[k] != refs[k])) for k in range(2))
        return cmds, limited != STATUS["NNVSIC_OK"], moved

    def _retreat_step(self, q: list[Array], w: list[Array], traj: list[Array],
                      poses: list[Any], jacs: list[Array]) -> StepResult:
        """RETREAT, FAULT: the front-end live and committed, the stages for the diagnostics."""
        ft_next = [s.copy() for s in self._ft]
        _ft_out, forces, _ = self._front_end(w, poses, ft_next)
        self._ft = ft_next
        _q, _d, cyc, obj = self._phase_inputs(traj)
        q_cmd1, q_cmd2, state_next, diag = self._cycle.step(
            q[0], q[1], forces[0], forces[1], obj[0], obj[1], obj[2], self.state, cyc)
        f_i = diag[self.layout.diag.offsets["f_I"]]
        if (all(np.all(np.isfinite(v)) for v in (q_cmd1, q_cmd2, state_next))
                and np.isfinite(f_i)):
            self._diag = diag
        return self._retreat(q, jacs)

    def _phase_end(self, phase: int, d: dict[str, Array]) -> None:
        """The end of a committed step (``phase_end`` of runtime/src/nnvsic.c)."""
        n_ramp, n_gap = self._lifecycle_cycles()
        if phase == PHASE["TARE"]:
            if not self._tare_wait and all(s.tare_left == 0 for s in self._ft):
                self._phase = self._tare_next
        elif phase == PHASE["APPROACH"]:
            if self._gap_k == 0:
                self._phase = PHASE["SQUEEZE"]
        elif phase == PHASE["SQUEEZE"]:
            if (self._ramp_k >= n_ramp and float(d["contact1"][0]) > 0.5
                    and float(d["contact2"][0]) > 0.5):
                self._phase = PHASE["HOLD"]
        elif phase == PHASE["RELEASE"]:
            if self._ramp_k == 0 and self._gap_k >= n_gap:
                self._lifecycle_rest()
                self._phase = PHASE["IDLE"]

    def step(self, q1: npt.ArrayLike, q2: npt.ArrayLike, w1: npt.ArrayLike, w2: npt.ArrayLike,
             xod: npt.ArrayLike, dxod: npt.ArrayLike, ddxod: npt.ArrayLike,
             seq1: int | None = None, seq2: int | None = None) -> StepResult:
        """One cycle with raw sensor wrenches (docs/runtime.md); seq None counts up by itself."""
        lay = self.layout
        sf = self._runtime.safety
        self.cycles += 1
        if seq1 is None or seq2 is None:
            self._auto_seq += 1
        seqs = [self._auto_seq if seq1 is None else int(seq1),
                self._auto_seq if seq2 is None else int(seq2)]
        for k in range(2):
            # serial-number order modulo 2^32: the number advances when (seq - last) mod 2^32
            # is in [1, 2^31); else it is stale (the count saturates at INT32_MAX)
            ahead = (seqs[k] - self._last_seq[k]) % 2**32
            if not self._seen_seq or 0 < ahead < 2**31:
                self._stale[k] = 0
                self._last_seq[k] = seqs[k] % 2**32
            else:
                self._stale[k] = min(self._stale[k] + 1, INT32_MAX)
        self._seen_seq = True

        q = [np.array(q1, dtype=float).reshape(lay.n1), np.array(q2, dtype=float).reshape(lay.n2)]
        w = [np.array(w1, dtype=float).reshape(6), np.array(w2, dtype=float).reshape(6)]
        traj = [np.array(x, dtype=float).reshape(6) for x in (xod, dxod, ddxod)]
        if not all(np.all(np.isfinite(v)) for v in (*q, *w, *traj)):
            return self._fault(STATUS["NNVSIC_E_NONFINITE"])
        margin = float(sf["q_fault_margin"])
        for k, (lo, hi) in enumerate((("q_lower1", "q_upper1"), ("q_lower2", "q_upper2"))):
            if np.any(q[k] < np.asarray(sf[lo]) - margin) or np.any(
                    q[k] > np.asarray(sf[hi]) + margin):
                return self._fault(STATUS["NNVSIC_E_JOINT_RANGE"])
        for wk in w:
            if np.any(np.abs(wk[:3]) > float(sf["force_range"])) or np.any(
                    np.abs(wk[3:]) > float(sf["torque_range"])):
                return self._fault(STATUS["NNVSIC_E_WRENCH_RANGE"])
        if max(self._stale) >= int(sf["stale_cycles"]):
            return self._fault(STATUS["NNVSIC_E_STALE_SENSOR"])
        poses = [self._kin[k](q[k]) for k in range(2)]
        jacs = [poses[k][2] for k in range(2)]
        if self._latch is not None:
            return self._retreat_step(q, w, traj, poses, jacs)
        phase = self._phase
        rest = phase in (PHASE["IDLE"], PHASE["TARE"])

        # 5. the F/T front-end (committed with the state), then the wrenches on the object;
        # in IDLE and TARE a window asked for starts at the first cycle whose command stands
        ft_next = [s.copy() for s in self._ft]
        wait = self._tare_wait
        if rest:
            _c, _l, moved = self._rest_command(q, jacs)
            if moved and any(s.tare_left > 0 for s in ft_next):
                for s in ft_next:  # the window starts again once the command stands
                    s.tare_left = 0
                wait = True
            elif not moved and wait:
                for s in ft_next:
                    s.start_tare(int(self._runtime.ft["tare_cycles"]))
                wait = False
        flags = FLAGS["TARING"] if any(s.tare_left > 0 for s in ft_next) else 0
        ft_out, forces, aborted = self._front_end(w, poses, ft_next)
        if aborted:
            flags |= FLAGS["TARE_ABORTED"]
        rk, gk, cyc, obj = self._phase_inputs(traj)
        q_cmd1, q_cmd2, state_next, diag = self._cycle.step(
            q[0], q[1], forces[0], forces[1], obj[0], obj[1], obj[2], self.state, cyc)
        f_i = diag[lay.diag.offsets["f_I"]]
        if not (all(np.all(np.isfinite(v)) for v in (q_cmd1, q_cmd2, state_next))
                and np.isfinite(f_i)):
            return self._fault(STATUS["NNVSIC_E_EVAL"])

        d = lay.diag.unpack(diag)
        if abs(float(d["f_I"][0])) > float(sf["f_internal_max"]):
            self._diag = diag
            r_o = np.array(pin.rpy.rpyToMatrix(*d["x_om"][3:6]))
            self._latch = _Latch(
                s=0.0, p0=[poses[k][0].copy() for k in range(2)],
                n=[SIDES[k] * r_o[:, 1] for k in range(2)],
                rot=[poses[k][1].copy() for k in range(2)])
            self._tare_wait = False
            for s in self._ft:
                s.tare_left = 0
            self._phase = PHASE["RETREAT"]
            return self._retreat(q, jacs)

        if rest:
            # IDLE, TARE: q_rest; no joint-limit or tracking warning
            sat = [-1, -1]
            track = np.zeros(2)
            over = [0, 0]
            cmds, acted, _moved = self._rest_command(q, jacs)
            if acted:
                flags |= FLAGS["CMD_LIMITED"]
        else:
            sat, track, over, flags = self._warnings(q_cmd1, q_cmd2, poses, d, flags)
            # 9. command limits
            cmds, limited = self._limit_both([q_cmd1, q_cmd2], q, jacs)
            if limited != STATUS["NNVSIC_OK"]:
                flags |= FLAGS["CMD_LIMITED"]
        status = STATUS["NNVSIC_OK"]
        for name, bits in (("NNVSIC_W_TRACKING", FLAGS["TRACKING1"] | FLAGS["TRACKING2"]),
                           ("NNVSIC_W_JOINT_LIMIT", FLAGS["JOINT_LIMIT1"] | FLAGS["JOINT_LIMIT2"]),
                           ("NNVSIC_W_CMD_LIMITED", FLAGS["CMD_LIMITED"])):
            if flags & bits:
                status = STATUS[name]
                break
        # 10. commit (IDLE and TARE keep the state of a fresh grasp), then the phase's end
        self._track_over = over
        self._ft = ft_next
        self._tare_wait = wait
        if not rest:
            self.state = state_next
        if phase == PHASE["HOLD"]:
            self._x_frozen = traj[0].copy()
        self._ramp_k, self._gap_k = rk, gk
        self._last_cmd = cmds
        self._diag = diag
        self._have_command = True
        res = self._result(status, cmds[0], cmds[1], flags, (sat[0], sat[1]), track,
                           (ft_out[0], ft_out[1]), phase=phase)
        self._phase_end(phase, d)
        return res

    def _warnings(self, q_cmd1: Array, q_cmd2: Array, poses: list[Any], d: dict[str, Array],
                  flags: int) -> tuple[list[int], Array, list[int], int]:
        """Step 8: a joint at its command limit, a tool point off its commanded point."""
        sf = self._runtime.safety
        po = self.layout.params.offsets
        # 8. warnings of the joint stage's command
        sat = []
        track = np.zeros(2)
        over = [0, 0]
        dt = float(self._params[po["scene_dt"]])
        for k, q_cmd in enumerate((q_cmd1, q_cmd2)):
            q_lo = self._params[self.layout.params.slice(f"ik_q_lo{k + 1}")]
            q_hi = self._params[self.layout.params.slice(f"ik_q_hi{k + 1}")]
            at = np.flatnonzero((q_cmd <= q_lo) | (q_cmd >= q_hi))
            sat.append(int(at[0]) if at.size else -1)
            if at.size:
                flags |= FLAGS[f"JOINT_LIMIT{k + 1}"]
            track[k] = float(np.linalg.norm(poses[k][0] - d[f"p_cmd{k + 1}"]))
            warn = float(sf["track_warn"])
            over[k] = self._track_over[k] + 1 if (warn > 0.0 and track[k] > warn) else 0
            if over[k] > 0 and over[k] * dt >= float(sf["track_time"]):
                flags |= FLAGS[f"TRACKING{k + 1}"]
        return sat, track, over, flags
