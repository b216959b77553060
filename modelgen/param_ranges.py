"""The one table of what every runtime parameter may be: the C checks, the schema and the twin.

Every value of ``nnvsic_params`` (the cycle's params vector, ``x_o0``, ``vsic_K0``, the sensors
and their payloads, the safety layer and the F/T front-end's settings) has one :class:`Range`
here. The same table

- is rendered into the generated ``nnvsic_params.c`` (``nnvsic_param_ranges``), which
  ``nnvsic_check_params`` in runtime/src/nnvsic.c walks (``nnvsic_init``, ``nnvsic_set_params``);
- gives the bounds of the config fields that set a parameter (``param=`` of
  :func:`modelgen.config._f`), so the TOML schema accepts what C accepts;
- checks the Python twin (:class:`modelgen.reference.controller.ReferenceController`), the
  binding's params (:class:`modelgen.binding.Controller`) and ``--param`` / ``--set``
  (:func:`modelgen.sim.loop.configure_controller`) through :func:`check_runtime`.

tests/test_param_ranges.py feeds the boundary values of every entry to all of them and
compares the verdicts. This module imports nothing of modelgen (config.py imports it).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

INF = math.inf
INT32_MAX = 2**31 - 1

MAX_MAGNITUDE = 1e9
"""Largest magnitude of any real parameter (and of any number of a config, modelgen.config).

Squared it stays finite in single precision (float32 reaches 3.4e38), so no accepted value makes
each cycle return NNVSIC_E_EVAL. It is the default bound of every ``real`` and ``order`` entry:
C, the schema, the twin and ``--param`` refuse the same values beyond it."""
BIG = MAX_MAGNITUDE

KINDS = ("real", "sign", "flag", "int", "order", "int_order")
"""``real``: finite and lo <= v <= hi; ``sign``: exactly -1 or +1; ``flag``: exactly 0 or 1;
``int``: an int32 in [lo, hi]; ``order``: finite, and v[i] <= upper[i] element by element;
``int_order``: an int32 in [lo, hi] and <= the int32 ``upper``."""


@dataclass(frozen=True)
class Range:
    """What one parameter block may hold.

    Attributes
    ----------
    name
        A block of the params vector (``"nnvsic_B"``; ``"nnvsic_theta0:b"`` for the widths of
        theta0), or a field of the struct: ``"x_o0"``, ``"vsic_K0"``, ``"sensor.R_ts"``,
        ``"sensor.p_ts"``, ``"sensor.sign"``, ``"sensor.payload_mass"``,
        ``"sensor.payload_com"`` (both sensors), ``"safety.NAME"``, ``"ft.NAME"``.
    lo, hi
        Inclusive bounds (``real`` and ``int``); -inf / inf: none beyond finiteness.
    kind
        One of :data:`KINDS`.
    upper
        For ``order`` and ``int_order``: the entry that bounds this one from above (same
        size).
    config
        The TOML field (``"section.field"``) whose value becomes this parameter one to one
        (a scalar field fills every element), or ``""`` when none does.
    why
        One phrase: why this range (it shows in the error message).
    """

    name: str
    lo: float = -BIG
    hi: float = BIG
    kind: str = "real"
    upper: str = ""
    config: str = ""
    why: str = ""

    def verdict(self, values: npt.ArrayLike, upper: npt.ArrayLike | None = None) -> str:
        """``""`` if every value is allowed, else what is wrong (one phrase)."""
        v = np.asarray(values, dtype=float).reshape(-1)
        if not np.all(np.isfinite(v)):
            return "must be finite"
        if self.kind == "sign":
            return "" if np.all((v == 1.0) | (v == -1.0)) else "must be +1 or -1"
        if self.kind == "flag":
            return "" if np.all((v == 0.0) | (v == 1.0)) else "must be 0 or 1"
        if self.kind in ("int", "int_order") and not np.all(v == np.round(v)):
            return "must be an integer"
        if self.kind == "int_order":
            u = np.asarray(upper, dtype=float).reshape(-1)
            if np.any(v > u):
                return f"must be <= {self.upper}"
        if self.kind == "order":
            u = np.asarray(upper, dtype=float).reshape(-1)
            if not np.all(np.isfinite(u)) or np.any(v > u):
                return f"must be <= {self.upper} element by element"
        if self.kind not in ("int", "int_order") and np.any(np.abs(v) > BIG):
            return f"must be at most {BIG:g} in magnitude"
        if np.any(v < self.lo):
            return f"must be >= {self.lo:g}"
        if np.any(v > self.hi):
            return f"must be <= {self.hi:g}"
        return ""

    def bounds_text(self) -> str:
        """The allowed values in words, for the docs."""
        if self.kind == "sign":
            return "+1 or -1"
        if self.kind == "flag":
            return "0 or 1"
        if self.kind == "order":
            return f"finite, <= `{self.upper}`"
        lo = "" if self.lo == -BIG else f"{self.lo:g} <= "
        hi = "" if self.hi == BIG else f" <= {self.hi:g}"
        what = "integer" if self.kind in ("int", "int_order") else "finite"
        text = f"{lo}x{hi}" if lo or hi else what
        return f"{text}, <= `{self.upper}`" if self.kind == "int_order" else text


def _r(name: str, lo: float = -BIG, hi: float = BIG, config: str = "", why: str = "",
       kind: str = "real") -> Range:
    return Range(name=name, lo=lo, hi=hi, kind=kind, config=config, why=why)


POSITIVE = 1e-9
"""The least value of a parameter that is divided by (an inertia, a scale): > 0 with margin."""

RANGES: tuple[Range, ...] = (
    # the params vector, in layout order
    _r("scene_dt", 1e-5, 1.0, "scene.dt", "the control period"),
    _r("scene_t_ref", 1e-5, BIG, "scene.t_ref", "divides the per-sample gains"),
    _r("scene_gravity", 0.0, BIG, "scene.gravity"),
    _r("object_mass_estimate", 0.0, BIG, "object.mass_estimate"),
    _r("hic_M", POSITIVE, BIG, "hic.M", "divides the object-level law"),
    _r("hic_B", 0.0, BIG, "hic.B"),
    _r("hic_K", 0.0, BIG, "hic.K"),
    _r("hic_mu_x", 0.0, 1.0, "hic.mu_x"),
    _r("hic_mu_f", 0.0, 1.0, "hic.mu_f"),
    _r("hic_f_ed", config="hic.f_ed"),
    _r("split_fe_deadband_force", 0.0, BIG, "split.fe_deadband_force"),
    _r("split_fe_deadband_torque", 0.0, BIG, "split.fe_deadband_torque"),
    Range("split_fe_accel", kind="flag", config="split.fe_accel"),
    _r("object_r1"), _r("object_r2"), _r("object_rot1"), _r("object_rot2"),
    _r("force_f_d", 0.0, BIG, "force.f_d"),
    _r("force_f_contact", 0.0, BIG, "force.f_contact"),
    _r("force_e_max", 1e-4, BIG, "force.e_max"),
    _r("force_tangential_K", 0.0, BIG, "force.tangential_K"),
    _r("cic_M", POSITIVE, BIG, "cic.M"), _r("cic_B", 0.0, BIG, "cic.B"),
    _r("cic_K", 0.0, BIG, "cic.K"),
    _r("vdic_M", POSITIVE, BIG, "vdic.M"), _r("vdic_B", POSITIVE, BIG, "vdic.B"),
    _r("vdic_sigma", 0.0, BIG, "vdic.sigma"), _r("vdic_phi_max", 0.0, BIG, "vdic.phi_max"),
    Range("vdic_hold_without_contact", kind="flag", config="vdic.hold_without_contact"),
    _r("vdic_tau", POSITIVE, BIG, "", "divides the update rate (time base M/B or t_ref)"),
    _r("vsic_M", POSITIVE, BIG, "vsic.M"), _r("vsic_B", 0.0, BIG, "vsic.B"),
    _r("vsic_lam", 0.0, BIG, "vsic.lam"), _r("vsic_K_max", 0.0, BIG, "vsic.K_max"),
    Range("vsic_sign", kind="sign"), Range("vsic_hold_without_contact", kind="flag",
                                           config="vsic.hold_without_contact"),
    Range("vsic_target", kind="flag"),
    _r("vsic_depth", 1e-6, BIG, "vsic.depth", "the target lies behind the surface"),
    _r("nnvsic_M", POSITIVE, BIG, "nnvsic.M"), _r("nnvsic_B", 0.0, BIG, "nnvsic.B"),
    _r("nnvsic_beta1", 0.0, BIG, "nnvsic.beta1"), _r("nnvsic_beta2", 0.0, BIG, "nnvsic.beta2"),
    Range("nnvsic_sign", kind="sign"), Range("nnvsic_leak0", kind="flag"),
    Range("nnvsic_project", kind="flag"), Range("nnvsic_inv_mass", kind="flag",
                                            config="nnvsic.inv_mass"),
    Range("nnvsic_error_term", kind="flag"), Range("nnvsic_output", kind="flag"),
    _r("nnvsic_rate_c", 0.0, BIG, "nnvsic.rate_c"), _r("nnvsic_rate_b", 0.0, BIG, "nnvsic.rate_b"),
    _r("nnvsic_rate_w", 0.0, BIG, "nnvsic.rate_w"),
    Range("nnvsic_hold_without_contact", kind="flag", config="nnvsic.hold_without_contact"),
    _r("nnvsic_e_scale", POSITIVE, BIG, "nnvsic.e_scale", "divides e"),
    _r("nnvsic_f_scale", POSITIVE, BIG, "nnvsic.f_scale", "divides df"),
    _r("nnvsic_b_min", POSITIVE, BIG, "nnvsic.b_min", "divides by the widths"),
    _r("nnvsic_w_max", 0.0, BIG, "nnvsic.w_max"), _r("nnvsic_c_max", 0.0, BIG, "nnvsic.c_max"),
    _r("nnvsic_k_eps", 1e-12, BIG, "nnvsic.k_eps", "guards a division"),
    _r("nnvsic_theta0:c"), _r("nnvsic_theta0:b", 1e-6, BIG, "nnvsic.b0", "divides by the widths"),
    _r("nnvsic_theta0:w", config="nnvsic.w0"),
    _r("ik_damping", 1e-6, BIG, "ik.damping", "keeps J J^T + lambda^2 I invertible"),
    _r("ik_gain", 0.0, 1.0, "ik.gain"), _r("ik_k_null", 0.0, 1.0, "ik.k_null"),
    _r("arm1_q_rest"), Range("ik_q_lo1", kind="order", upper="ik_q_hi1"), _r("ik_q_hi1"),
    _r("arm2_q_rest"), Range("ik_q_lo2", kind="order", upper="ik_q_hi2"), _r("ik_q_hi2"),
    # the rest of nnvsic_params
    _r("x_o0", config="object.pose0"),
    _r("vsic_K0", 0.0, BIG, "vsic.K0"),
    _r("sensor.R_ts"), _r("sensor.p_ts"),
    Range("sensor.sign", kind="sign", config="arm1.ft_sign"),
    Range("safety.q_lower1", kind="order", upper="safety.q_upper1"), _r("safety.q_upper1"),
    Range("safety.q_lower2", kind="order", upper="safety.q_upper2"), _r("safety.q_upper2"),
    _r("safety.q_fault_margin", 0.0, BIG, "safety.q_fault_margin"),
    _r("safety.force_range", 0.0, BIG, "safety.force_range"),
    _r("safety.torque_range", 0.0, BIG, "safety.torque_range"),
    _r("safety.f_internal_max", 0.0, BIG, "safety.f_internal_max"),
    _r("safety.retreat_speed", 0.0, BIG, "safety.retreat_speed"),
    _r("safety.retreat_distance", 0.0, BIG, "safety.retreat_distance"),
    _r("safety.qd_max", 0.0, BIG, "safety.qd_max", "a speed (rad/s or m/s)"),
    _r("safety.v_tool_max", 0.0, BIG, "safety.v_tool_max"),
    _r("safety.track_warn", 0.0, BIG, "safety.track_warn", "a distance; 0: off"),
    _r("safety.track_time", 0.0, BIG, "safety.track_time", "a duration"),
    _r("safety.stale_cycles", 1, INT32_MAX, "safety.stale_cycles", "an int32 count",
       kind="int"),
    # the F/T front-end (nnvsic_ft_params) and the payloads beyond the sensors
    _r("ft.cutoff_hz", 0.0, BIG, "ft.cutoff_hz", "a frequency; 0: no filter"),
    _r("ft.tare_max", 0.0, BIG, "ft.tare_max", "a force; 0: no contact check"),
    _r("ft.tare_cycles", 0, INT32_MAX, "ft.tare_cycles", "an int32 count; 0: no tare",
       kind="int"),
    Range("ft.tare_at_reset", 0.0, 1.0, kind="int_order", upper="ft.tare_cycles",
          config="ft.tare_at_reset", why="1 (tare at reset) needs tare_cycles >= 1"),
    _r("sensor.payload_com", config="arm1.ft_payload_com"),
    _r("sensor.payload_mass", 0.0, BIG, "arm1.ft_payload_mass", "a mass"),
    _r("lifecycle.standoff", 0.0, BIG, "lifecycle.standoff", "a distance"),
    _r("lifecycle.approach_speed", POSITIVE, BIG, "lifecycle.approach_speed",
       "a speed; 0 would never arrive"),
    _r("lifecycle.ramp_time", 0.0, BIG, "lifecycle.ramp_time", "a duration; 0: a step"),
)
"""Every parameter's range, cycle blocks first (in layout order), then the struct's fields."""

BY_NAME: dict[str, Range] = {r.name: r for r in RANGES}
BY_CONFIG: dict[str, Range] = {r.config: r for r in RANGES if r.config}

THETA_PARTS = ("c", "b", "w")
"""Sub-blocks of nnvsic_theta0 = [c (2n); b (2n); W (n)] for n nodes."""


def config_bounds(name: str) -> dict[str, Any]:
    """Metadata of the config field that sets parameter ``name``: ``min``/``max``/``values``."""
    r = BY_NAME[name]
    if r.kind == "sign":
        return {"values": (-1.0, 1.0)}
    md: dict[str, Any] = {}
    if r.lo != -BIG:
        md["min"] = r.lo
    if r.hi != BIG:
        md["max"] = r.hi
    return md


def cycle_slice(name: str, offsets: Mapping[str, int], sizes: Mapping[str, int]) -> slice:
    """Index range in the params vector of a cycle entry (``nnvsic_theta0:b`` included)."""
    block, _, part = name.partition(":")
    start, size = offsets[block], sizes[block]
    if not part:
        return slice(start, start + size)
    n = size // 5  # theta = 2n centres, 2n widths, n weights (N = 2 inputs)
    first = {"c": 0, "b": 2 * n, "w": 4 * n}[part]
    length = {"c": 2 * n, "b": 2 * n, "w": n}[part]
    return slice(start + first, start + first + length)


def is_cycle(r: Range) -> bool:
    """True for an entry of the params vector (not a field of the rest of the struct)."""
    return "." not in r.name and r.name not in ("x_o0", "vsic_K0")


@dataclass(frozen=True)
class Values:
    """Every value of one ``nnvsic_params``, in the shape :func:`check_runtime` reads.

    Attributes
    ----------
    cycle
        The params vector; ``offsets``/``sizes`` its layout (block name -> index, length).
    x_o0, vsic_K0
        Initial object pose (6,), initial VSIC stiffness (N/m).
    sensors
        Per arm (R_ts (9,), p_ts (3,), sign).
    safety
        The ``nnvsic_safety`` fields by name.
    payloads
        Per arm (payload mass (kg), centre of mass (3,) in the sensor frame (m)).
    ft
        The ``nnvsic_ft_params`` fields by name.
    """

    cycle: np.ndarray
    offsets: Mapping[str, int]
    sizes: Mapping[str, int]
    x_o0: np.ndarray
    vsic_K0: float
    sensors: Sequence[tuple[Any, Any, float]]
    safety: Mapping[str, Any]
    payloads: Sequence[tuple[float, Any]]
    ft: Mapping[str, Any]
    lifecycle: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    def block(self, name: str) -> list[np.ndarray]:
        """The values of entry ``name`` (one array; two for the sensors' fields)."""
        if name.startswith("sensor.payload_"):
            k = ("payload_mass", "payload_com").index(name.split(".", 1)[1])
            return [np.asarray(p[k], dtype=float).reshape(-1) for p in self.payloads]
        if name.startswith("sensor."):
            k = ("R_ts", "p_ts", "sign").index(name.split(".", 1)[1])
            return [np.asarray(s[k], dtype=float).reshape(-1) for s in self.sensors]
        if name.startswith("ft."):
            return [np.asarray([self.ft[name.split(".", 1)[1]]], dtype=float)]
        if name.startswith("safety."):
            return [np.asarray(self.safety[name.split(".", 1)[1]], dtype=float).reshape(-1)]
        if name.startswith("lifecycle."):
            return [np.asarray(self.lifecycle[name.split(".", 1)[1]], dtype=float).reshape(-1)]
        if name == "x_o0":
            return [np.asarray(self.x_o0, dtype=float).reshape(-1)]
        if name == "vsic_K0":
            return [np.asarray([self.vsic_K0], dtype=float)]
        return [np.asarray(self.cycle, dtype=float)[cycle_slice(name, self.offsets,
                                                                self.sizes)]]


def check_runtime(values: Values) -> str:
    """``""`` when every parameter is in its range, else one line naming the first that is not.

    The same walk as ``nnvsic_check_params`` over the generated table, in the same order.
    """
    for r in RANGES:
        uppers = values.block(r.upper) if r.kind in ("order", "int_order") else None
        for k, v in enumerate(values.block(r.name)):
            why = r.verdict(v, uppers[k] if uppers is not None else None)
            if why:
                shown = v.tolist() if v.size > 1 else float(v[0])
                because = f" ({r.why})" if r.why else ""
                return f"parameter {r.name} {why}{because}, got {shown}"
    return ""


def docs_table() -> str:
    """The ranges as a Markdown table (docs/runtime.md, written by ``make docs``)."""
    rows = ["| parameter | allowed | set by (TOML) |", "| --- | --- | --- |"]
    for r in RANGES:
        where = f"`{r.config}`" if r.config else "(derived)"
        if r.config.startswith("arm1."):  # the same field of both arm tables
            where = f"`{r.config}`, `arm2.{r.config.split('.', 1)[1]}`"
        rows.append(f"| `{r.name}` | {r.bounds_text()} | {where} |")
    return "\n".join(rows)
