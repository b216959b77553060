"""Layout of the control cycle's flat vectors (state, params, diag) and their values from a config.

This is interface, not algorithm: the symbolic cycle, the reference cycle, the generated C
header and the runtime all index ``state``, ``params`` and ``diag`` through these layouts, so
they agree on where each quantity sits. The equations are in ``docs/cycle.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.config import SceneConfig
from modelgen.param_ranges import Values, check_runtime
from modelgen.robots import ArmModel

Array = npt.NDArray[np.float64]

METHODS = ("cic", "vdic", "vsic", "nnvsic")
"""The manipulator-level laws of the paper's Table 2, in its order (Methods 1-3, then ours)."""

N_INPUTS = 2
"""Inputs of the WNN: X = [e / e_s, df / f_s]."""

UNBOUNDED = 1e9
"""Stand-in for an infinite joint limit (continuous joints) in the params vector (rad)."""


@dataclass(frozen=True)
class Field:
    """One named block of a flat vector."""

    name: str
    size: int
    unit: str
    doc: str


class Layout:
    """Ordered named blocks of a flat float vector, with offsets.

    Parameters
    ----------
    name
        ``"state"``, ``"params"`` or ``"diag"``.
    fields
        The blocks, in storage order.
    """

    def __init__(self, name: str, fields: list[Field]) -> None:
        self.name = name
        self.fields = tuple(fields)
        self.offsets: dict[str, int] = {}
        off = 0
        for f in self.fields:
            if f.name.upper() in (n.upper() for n in self.offsets):
                raise ValueError(f"duplicate field {f.name} in layout {name} (names must "
                                 "differ in upper case: they become C macros)")
            self.offsets[f.name] = off
            off += f.size
        self.size = off
        self._by_name = {f.name: f for f in self.fields}

    def field(self, name: str) -> Field:
        """The block called ``name``."""
        return self._by_name[name]

    def slice(self, name: str) -> slice:
        """Index range of block ``name``."""
        off = self.offsets[name]
        return slice(off, off + self._by_name[name].size)

    def zeros(self) -> Array:
        """A vector of this layout, all zero."""
        return np.zeros(self.size)

    def pack(self, values: dict[str, npt.ArrayLike]) -> Array:
        """Vector from a dict of every block (each scalar or of the block's size)."""
        missing = set(self.offsets) - set(values)
        extra = set(values) - set(self.offsets)
        if missing or extra:
            raise ValueError(f"{self.name}: missing {sorted(missing)}, unknown {sorted(extra)}")
        out = self.zeros()
        for f in self.fields:
            v = np.asarray(values[f.name], dtype=float).reshape(-1)
            if v.size != f.size:
                raise ValueError(f"{self.name}.{f.name}: expected {f.size} values, got {v.size}")
            out[self.slice(f.name)] = v
        return out

    def unpack(self, vec: npt.ArrayLike) -> dict[str, Array]:
        """Dict of every block (arrays of the block's size) from a vector of this layout."""
        v = np.asarray(vec, dtype=float).reshape(-1)
        if v.size != self.size:
            raise ValueError(f"{self.name}: expected {self.size} values, got {v.size}")
        return {f.name: v[self.slice(f.name)].copy() for f in self.fields}

    def unpack_scalars(self, vec: npt.ArrayLike) -> dict[str, Array | float]:
        """Like :meth:`unpack`, with every one-element block a Python float.

        ``diag["f_I"]``, ``diag["K1"]``: what a step result gives.
        """
        out: dict[str, Array | float] = {}
        for name, block in self.unpack(vec).items():
            out[name] = float(block[0]) if block.size == 1 else block
        return out


@dataclass(frozen=True)
class CycleLayout:
    """The three layouts of one scene (they depend on the arms' sizes and the WNN size)."""

    n1: int
    n2: int
    n_nodes: int
    state: Layout
    params: Layout
    diag: Layout

    @property
    def n_theta(self) -> int:
        """Length of one arm's WNN parameter vector theta = [c, b, W]."""
        return self.n_nodes * (2 * N_INPUTS + 1)


def cycle_layout(n1: int, n2: int, n_nodes: int) -> CycleLayout:
    """Build the layouts for arms of ``n1`` and ``n2`` joints and a WNN of ``n_nodes`` nodes."""
    p = n_nodes * (2 * N_INPUTS + 1)
    state = Layout("state", [
        Field("x_om", 6, "m|rad", "commanded object pose [p; rpy] in {W} (HIC state)"),
        Field("dx_om", 6, "m/s|rad/s", "its rate"),
        Field("e1", 3, "m", "offset of arm 1's command from its reference, signed {O} axes"),
        Field("de1", 3, "m/s", "its rate"),
        Field("e2", 3, "m", "offset of arm 2's command from its reference, signed {O} axes"),
        Field("de2", 3, "m/s", "its rate"),
        Field("theta1", p, "mixed", "WNN parameters [c; b; W] of arm 1 (NNVSIC)"),
        Field("theta2", p, "mixed", "WNN parameters [c; b; W] of arm 2 (NNVSIC)"),
        Field("phi1", 1, "m/s", "adaptive term Phi of arm 1 (VDIC)"),
        Field("phi2", 1, "m/s", "adaptive term Phi of arm 2 (VDIC)"),
        Field("k1", 1, "N/m", "adaptive stiffness of arm 1 (VSIC)"),
        Field("k2", 1, "N/m", "adaptive stiffness of arm 2 (VSIC)"),
    ])
    params = Layout("params", [
        Field("scene_dt", 1, "s", "control period"),
        Field("scene_t_ref", 1, "s", "sample period of the per-sample gains sigma, lambda"),
        Field("scene_gravity", 1, "m/s^2", "gravity acceleration"),
        Field("object_mass_estimate", 1, "kg", "estimated object mass"),
        Field("hic_M", 6, "kg|kg m^2", "object-level inertia per axis"),
        Field("hic_B", 6, "N s/m|N m s", "object-level damping per axis"),
        Field("hic_K", 6, "N/m|N m", "object-level stiffness per axis"),
        Field("hic_mu_x", 1, "", "position-mode selector"),
        Field("hic_mu_f", 1, "", "force-mode selector"),
        Field("hic_f_ed", 6, "N|N m", "desired external wrench (force mode)"),
        Field("split_fe_deadband_force", 1, "N", "dead band of the force components of f_e"),
        Field("split_fe_deadband_torque", 1, "N m", "dead band of the torque components of f_e"),
        Field("split_fe_accel", 1, "", "1: add m xdd_od to f_e; 0: not"),
        Field("object_r1", 3, "m", "grasp offset of tool 1 in {O} (estimated geometry)"),
        Field("object_r2", 3, "m", "grasp offset of tool 2 in {O}"),
        Field("object_rot1", 9, "", "grasp orientation of tool 1 in {O}, column-major"),
        Field("object_rot2", 9, "", "grasp orientation of tool 2 in {O}, column-major"),
        Field("force_f_d", 1, "N", "desired internal force"),
        Field("force_f_contact", 1, "N", "normal force of contact (adaptation gate)"),
        Field("force_e_max", 1, "m", "bound on each component of e_i"),
        Field("force_tangential_K", 1, "N/m", "stiffness of the tangential axes of every method"),
        Field("cic_M", 1, "kg", "CIC inertia"),
        Field("cic_B", 1, "N s/m", "CIC damping"),
        Field("cic_K", 1, "N/m", "CIC stiffness"),
        Field("vdic_M", 1, "kg", "VDIC inertia"),
        Field("vdic_B", 1, "N s/m", "VDIC damping"),
        Field("vdic_sigma", 1, "", "VDIC update rate per t_ref"),
        Field("vdic_phi_max", 1, "m/s", "VDIC bound on |Phi|"),
        Field("vdic_hold_without_contact", 1, "", "1: hold Phi without contact"),
        Field("vdic_tau", 1, "s", "time base of sigma: M/B (impedance) or t_ref (sample)"),
        Field("vsic_M", 1, "kg", "VSIC inertia"),
        Field("vsic_B", 1, "N s/m", "VSIC damping"),
        Field("vsic_lam", 1, "1/m", "VSIC update rate per t_ref"),
        Field("vsic_K_max", 1, "N/m", "VSIC bound on K"),
        Field("vsic_sign", 1, "", "-1: K falls with df (descent); +1: K grows (printed)"),
        Field("vsic_hold_without_contact", 1, "", "1: hold K without contact"),
        Field("vsic_target", 1, "", "1: K pulls e towards vsic_depth against -f (law target)"),
        Field("vsic_depth", 1, "m", "depth of the target behind the estimated surface"),
        Field("nnvsic_M", 1, "kg", "NNVSIC inertia"),
        Field("nnvsic_B", 1, "N s/m", "NNVSIC damping"),
        Field("nnvsic_beta1", 1, "1/s", "leakage gain"),
        Field("nnvsic_beta2", 1, "", "force-error gain"),
        Field("nnvsic_sign", 1, "", "sign of the beta2 term: -1 descent, +1 as printed"),
        Field("nnvsic_leak0", 1, "", "1: leak towards theta0; 0: towards 0 (as printed)"),
        Field("nnvsic_project", 1, "", "1: project theta into its bounds; 0: not"),
        Field("nnvsic_inv_mass", 1, "", "1: scale the Gamma e' term by 1/M"),
        Field("nnvsic_error_term", 1, "", "1: the Gamma term takes e instead of e' (error_term "
              "offset); 0: e' (rate)"),
        Field("nnvsic_output", 1, "", "1: the WNN output is K(t), the law's term K e (output "
              "stiffness)"),
        Field("nnvsic_rate_c", 1, "", "adaptation rate of the centres c (multiplies their rows)"),
        Field("nnvsic_rate_b", 1, "", "adaptation rate of the widths b"),
        Field("nnvsic_rate_w", 1, "", "adaptation rate of the weights W"),
        Field("nnvsic_hold_without_contact", 1, "", "1: hold theta without contact"),
        Field("nnvsic_e_scale", 1, "m", "e_s"),
        Field("nnvsic_f_scale", 1, "N", "f_s"),
        Field("nnvsic_b_min", 1, "", "projection: lower bound of b"),
        Field("nnvsic_w_max", 1, "N", "projection: bound on |W|"),
        Field("nnvsic_c_max", 1, "", "projection: bound on |c|"),
        Field("nnvsic_k_eps", 1, "m", "guard of the reported stiffness"),
        Field("nnvsic_theta0", p, "mixed", "initial WNN parameters (and leakage target)"),
        Field("ik_damping", 1, "", "DLS damping lambda"),
        Field("ik_gain", 1, "", "fraction of the pose error removed per cycle"),
        Field("ik_k_null", 1, "", "null-space pull towards q_rest"),
        Field("arm1_q_rest", n1, "rad|m", "rest posture of arm 1"),
        Field("ik_q_lo1", n1, "rad|m", "lowest command of arm 1 (limit + margin)"),
        Field("ik_q_hi1", n1, "rad|m", "highest command of arm 1 (limit - margin)"),
        Field("arm2_q_rest", n2, "rad|m", "rest posture of arm 2"),
        Field("ik_q_lo2", n2, "rad|m", "lowest command of arm 2"),
        Field("ik_q_hi2", n2, "rad|m", "highest command of arm 2"),
    ])
    diag = Layout("diag", [
        Field("f_I", 1, "N", "tracked internal force 1/2 sum_i n_i . f_Ii (compression > 0)"),
        Field("f_e", 6, "N|N m", "external wrench estimate on the object, {W}"),
        Field("fI", 12, "N|N m", "internal wrenches [f_I1; f_I2], {W}"),
        Field("fM", 12, "N|N m", "motion wrenches [f_M1; f_M2], {W}"),
        Field("Fnet", 6, "N|N m", "net wrench G F on the object at its centre, {W}"),
        Field("x_om", 6, "m|rad", "commanded object pose after this cycle"),
        Field("K1", 1, "N/m", "reported stiffness of arm 1 on the squeeze axis"),
        Field("K2", 1, "N/m", "reported stiffness of arm 2"),
        Field("Fhat1", 1, "N", "WNN output of arm 1 (NNVSIC; 0 otherwise)"),
        Field("Fhat2", 1, "N", "WNN output of arm 2"),
        Field("lyap1", 1, "1/s", "margin of the paper's Lyapunov condition for arm 1, "
              "min(alpha_1, alpha_2) (NNVSIC; 0 otherwise)"),
        Field("lyap2", 1, "1/s", "the same for arm 2"),
        Field("e1", 3, "m", "offset e_1 after this cycle"),
        Field("e2", 3, "m", "offset e_2 after this cycle"),
        Field("df1", 3, "N", "force error df_1 (signed {O} axes)"),
        Field("df2", 3, "N", "force error df_2"),
        Field("contact1", 1, "", "1 when tool 1 is in contact"),
        Field("contact2", 1, "", "1 when tool 2 is in contact"),
        Field("p_T1", 3, "m", "measured tool point 1 (FK of q1), {W}"),
        Field("p_T2", 3, "m", "measured tool point 2, {W}"),
        Field("p_cmd1", 3, "m", "commanded tool point 1 (x_1m), {W}"),
        Field("p_cmd2", 3, "m", "commanded tool point 2, {W}"),
    ])
    return CycleLayout(n1=n1, n2=n2, n_nodes=n_nodes, state=state, params=params, diag=diag)


def layout_of(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel]) -> CycleLayout:
    """The layouts of a scene."""
    return cycle_layout(arms[0].n, arms[1].n, cfg.nnvsic.n_nodes)


def initial_theta(n_nodes: int, w0: float, b0: float, c_span: float) -> Array:
    """theta0 = [c; b; W] of one arm (node by node; docs/cycle.md).

    The centres sit on a grid of ``ceil(n/2)`` values of X_1 times 2 values of X_2 (one when
    n = 1), both spread evenly over ``[-c_span, c_span]``; every width is ``b0``, every weight
    ``w0``.
    """
    n_v = 2 if n_nodes >= 2 else 1
    n_u = math.ceil(n_nodes / n_v)
    us = np.linspace(-c_span, c_span, n_u) if n_u > 1 else np.zeros(1)
    vs = np.linspace(-c_span, c_span, n_v) if n_v > 1 else np.zeros(1)
    centres = [(u, v) for u in us for v in vs][:n_nodes]
    c = np.array(centres, dtype=float).reshape(-1)
    b = np.full(n_nodes * N_INPUTS, b0)
    w = np.full(n_nodes, w0)
    return np.concatenate([c, b, w])


def default_params(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel]) -> Array:
    """The params vector of a scene's config (the runtime's default parameter struct)."""
    lay = layout_of(cfg, arms)
    half = 0.5 * cfg.object.width_estimate
    nn, ik = cfg.nnvsic, cfg.ik
    exact = nn.law == "paper_exact"

    def limits(arm: ArmModel) -> tuple[Array, Array]:
        lo = np.where(np.isfinite(arm.lower), arm.lower + ik.q_margin, -UNBOUNDED)
        hi = np.where(np.isfinite(arm.upper), arm.upper - ik.q_margin, UNBOUNDED)
        return lo, hi

    lo1, hi1 = limits(arms[0])
    lo2, hi2 = limits(arms[1])
    values: dict[str, npt.ArrayLike] = {
        "scene_dt": cfg.scene.dt, "scene_t_ref": cfg.scene.t_ref,
        "scene_gravity": cfg.scene.gravity,
        "object_mass_estimate": cfg.object.mass_estimate,
        "hic_M": cfg.hic.M, "hic_B": cfg.hic.B, "hic_K": cfg.hic.K,
        "hic_mu_x": cfg.hic.mu_x, "hic_mu_f": cfg.hic.mu_f, "hic_f_ed": cfg.hic.f_ed,
        "split_fe_deadband_force": cfg.split.fe_deadband_force,
        "split_fe_deadband_torque": cfg.split.fe_deadband_torque,
        "split_fe_accel": float(cfg.split.fe_accel),
        "object_r1": [0.0, -half, 0.0], "object_r2": [0.0, half, 0.0],
        "object_rot1": pin.rpy.rpyToMatrix(*cfg.object.grasp1_rpy).reshape(-1, order="F"),
        "object_rot2": pin.rpy.rpyToMatrix(*cfg.object.grasp2_rpy).reshape(-1, order="F"),
        "force_f_d": cfg.force.f_d, "force_f_contact": cfg.force.f_contact,
        "force_e_max": cfg.force.e_max,
        "force_tangential_K": cfg.force.tangential_K,
        "cic_M": cfg.cic.M, "cic_B": cfg.cic.B, "cic_K": cfg.cic.K,
        "vdic_M": cfg.vdic.M, "vdic_B": cfg.vdic.B, "vdic_sigma": cfg.vdic.sigma,
        "vdic_phi_max": cfg.vdic.phi_max,
        "vdic_hold_without_contact": float(cfg.vdic.hold_without_contact),
        "vsic_M": cfg.vsic.M, "vsic_B": cfg.vsic.B, "vsic_lam": cfg.vsic.lam,
        "vdic_tau": (cfg.vdic.M / cfg.vdic.B if cfg.vdic.time_base == "impedance"
                     else cfg.scene.t_ref),
        "vsic_K_max": cfg.vsic.K_max, "vsic_sign": -1.0 if cfg.vsic.law == "descent" else 1.0,
        "vsic_hold_without_contact": float(cfg.vsic.hold_without_contact),
        "vsic_target": float(cfg.vsic.law == "target"), "vsic_depth": cfg.vsic.depth,
        "nnvsic_M": nn.M, "nnvsic_B": nn.B, "nnvsic_beta1": nn.beta1, "nnvsic_beta2": nn.beta2,
        "nnvsic_sign": 1.0 if exact else -1.0, "nnvsic_leak0": 0.0 if exact else 1.0,
        "nnvsic_project": 0.0 if exact else 1.0, "nnvsic_inv_mass": float(nn.inv_mass),
        "nnvsic_rate_c": 1.0 if exact else nn.rate_c, "nnvsic_rate_b": 1.0 if exact else nn.rate_b,
        "nnvsic_rate_w": 1.0 if exact else nn.rate_w,
        "nnvsic_hold_without_contact": float(nn.hold_without_contact),
        "nnvsic_error_term": float(nn.error_term == "offset"),
        "nnvsic_output": float(nn.output == "stiffness"),
        "nnvsic_e_scale": nn.e_scale, "nnvsic_f_scale": nn.f_scale, "nnvsic_b_min": nn.b_min,
        "nnvsic_w_max": nn.w_max, "nnvsic_c_max": nn.c_max, "nnvsic_k_eps": nn.k_eps,
        "nnvsic_theta0": initial_theta(nn.n_nodes, nn.w0, nn.b0, nn.c_span),
        "ik_damping": ik.damping, "ik_gain": ik.gain, "ik_k_null": ik.k_null,
        "arm1_q_rest": arms[0].q_rest, "ik_q_lo1": lo1, "ik_q_hi1": hi1,
        "arm2_q_rest": arms[1].q_rest, "ik_q_lo2": lo2, "ik_q_hi2": hi2,
    }
    return lay.params.pack(values)


def reset_state(lay: CycleLayout, x_o0: npt.ArrayLike, theta0: npt.ArrayLike,
                k0: float) -> Array:
    """The state after a reset (docs/runtime.md, ``nnvsic_reset``).

    Object command at ``x_o0`` at rest, e = de = 0, theta = theta0, phi = 0, VSIC stiffness
    ``k0``.
    """
    return lay.state.pack({
        "x_om": x_o0, "dx_om": np.zeros(6),
        "e1": np.zeros(3), "de1": np.zeros(3), "e2": np.zeros(3), "de2": np.zeros(3),
        "theta1": theta0, "theta2": theta0, "phi1": 0.0, "phi2": 0.0, "k1": k0, "k2": k0,
    })


def initial_state(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel]) -> Array:
    """The state at start of a scene's config (:func:`reset_state` with its values)."""
    theta0 = initial_theta(cfg.nnvsic.n_nodes, cfg.nnvsic.w0, cfg.nnvsic.b0, cfg.nnvsic.c_span)
    return reset_state(layout_of(cfg, arms), cfg.object.pose0, theta0, cfg.vsic.K0)


@dataclass(frozen=True)
class RuntimeParams:
    """Every parameter of the runtime (the C struct ``nnvsic_params``), from a config.

    Attributes
    ----------
    cycle
        The cycle's params vector (:func:`default_params`).
    x_o0
        Initial object pose [p; rpy] in {W}, (6,).
    vsic_k0
        Initial VSIC stiffness (N/m).
    sensors
        Per arm: R_ts (9, column-major), p_ts (3, m), sign (+-1).
    safety
        The fields of ``nnvsic_safety`` by name (joint limits as arrays).
    payloads
        Per arm: payload mass (kg) and centre of mass (3, m, sensor frame) beyond the sensor.
    ft
        The fields of ``nnvsic_ft_params`` by name (``FT_FIELDS``).
    lifecycle
        The fields of ``nnvsic_lifecycle`` by name (``LIFECYCLE_FIELDS``).
    """

    cycle: Array
    x_o0: Array
    vsic_k0: float
    sensors: tuple[tuple[Array, Array, float], tuple[Array, Array, float]]
    safety: dict[str, Array | float | int]
    payloads: tuple[tuple[float, Array], tuple[float, Array]]
    ft: dict[str, float | int]
    lifecycle: dict[str, float]


def runtime_params(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel]) -> RuntimeParams:
    """The runtime parameters of a scene's config (``nnvsic_default_params`` in C)."""
    sensors = []
    for sec, arm in zip(cfg.arms, arms, strict=True):
        mount = arm.ft_frame  # the config's ft_frame, a named URDF frame resolved
        rot = np.array(pin.rpy.rpyToMatrix(*mount.rpy)).reshape(-1, order="F")
        sensors.append((rot, np.array(mount.xyz, dtype=float), float(sec.ft_sign)))
    sf = cfg.safety

    def lim(a: Array, sign: float) -> Array:
        return np.where(np.isfinite(a), a, sign * UNBOUNDED)

    safety: dict[str, Array | float | int] = {
        "q_lower1": lim(arms[0].lower, -1.0), "q_upper1": lim(arms[0].upper, 1.0),
        "q_lower2": lim(arms[1].lower, -1.0), "q_upper2": lim(arms[1].upper, 1.0),
        "q_fault_margin": sf.q_fault_margin, "force_range": sf.force_range,
        "torque_range": sf.torque_range, "f_internal_max": sf.f_internal_max,
        "retreat_speed": sf.retreat_speed, "retreat_distance": sf.retreat_distance,
        "qd_max": sf.qd_max, "v_tool_max": sf.v_tool_max, "track_warn": sf.track_warn,
        "track_time": sf.track_time, "stale_cycles": sf.stale_cycles,
    }
    payloads = tuple((float(sec.ft_payload_mass), np.array(sec.ft_payload_com, dtype=float))
                     for sec in cfg.arms)
    ft: dict[str, float | int] = {"cutoff_hz": float(cfg.ft.cutoff_hz),
                                  "tare_cycles": int(cfg.ft.tare_cycles),
                                  "tare_at_reset": int(cfg.ft.tare_at_reset),
                                  "tare_max": float(cfg.ft.tare_max)}
    lifecycle = {name: float(getattr(cfg.lifecycle, name)) for name in LIFECYCLE_FIELDS}
    return RuntimeParams(cycle=default_params(cfg, arms), x_o0=np.array(cfg.object.pose0),
                         vsic_k0=cfg.vsic.K0, sensors=(sensors[0], sensors[1]), safety=safety,
                         payloads=(payloads[0], payloads[1]), ft=ft, lifecycle=lifecycle)


SAFETY_FIELDS = ("q_lower1", "q_upper1", "q_lower2", "q_upper2", "q_fault_margin",
                 "force_range", "torque_range", "f_internal_max", "retreat_speed",
                 "retreat_distance", "qd_max", "v_tool_max", "track_warn", "track_time",
                 "stale_cycles")
"""Fields of ``nnvsic_safety``, in the order of the C struct."""

LIFECYCLE_FIELDS = ("standoff", "approach_speed", "ramp_time")
"""Fields of ``nnvsic_lifecycle`` (all real), in the order of the C struct."""

FT_FIELDS = ("cutoff_hz", "tare_cycles", "tare_at_reset", "tare_max")
"""Fields of ``nnvsic_ft_params`` (nnvsic_ft.h), in the order of the C struct; the middle two
are int32."""

def range_values(lay: CycleLayout, rt: RuntimeParams, cycle: npt.ArrayLike | None = None
                 ) -> Values:
    """The values of ``rt`` (with ``cycle`` in place of ``rt.cycle`` if given) for the checks."""
    return Values(cycle=np.asarray(rt.cycle if cycle is None else cycle, dtype=float),
                  offsets=lay.params.offsets,
                  sizes={f.name: f.size for f in lay.params.fields}, x_o0=rt.x_o0,
                  vsic_K0=rt.vsic_k0, sensors=rt.sensors, safety=rt.safety,
                  payloads=rt.payloads, ft=rt.ft, lifecycle=rt.lifecycle)


def check_params(lay: CycleLayout, rt: RuntimeParams, cycle: npt.ArrayLike | None = None
                 ) -> str:
    """``nnvsic_check_params`` in Python: ``""``, or one line naming the first bad parameter.

    The ranges are :data:`modelgen.param_ranges.RANGES`, the table the C checks are
    generated from (the F/T front-end's settings and the payloads included).
    """
    return check_runtime(range_values(lay, rt, cycle))


def controller_start(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel], method: str
                     ) -> tuple[CycleLayout, RuntimeParams, str]:
    """What every controller's constructor starts from: the C binding's and the twin's.

    Returns the scene's layouts, its runtime parameters (``nnvsic_default_params``) and
    :func:`check_params` of them: ``""``, or one line naming the first parameter out of range
    (``nnvsic_init``'s NNVSIC_E_PARAMS).

    Raises
    ------
    ValueError
        When ``method`` is none of :data:`METHODS`.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got '{method}'")
    layout = layout_of(cfg, arms)
    rt = runtime_params(cfg, arms)
    return layout, rt, check_params(layout, rt)

