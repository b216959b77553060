"""One name per controller parameter: the scene TOML's ``section.field``, for ``--param`` too.

Every block of the cycle's params vector (``NNVSIC_PARAM_<BLOCK>`` in C) is computed from one
field of the scene config (:data:`PARAM_SOURCES`), and that field's TOML name is the name
``--param`` takes: ``--param nnvsic.B=5000`` sets what ``[nnvsic] B = 5000`` would, checked by
the same schema, through the same conversion (:func:`modelgen.cycle_layout.default_params`),
without regeneration. The C header names the TOML field of each block. The old ``--param``
names of the blocks (``nn_B``) still work where the value passes unchanged, with a one-line
deprecation (:data:`DEPRECATED`); the others are refused with one line naming the field.
"""

from __future__ import annotations

import dataclasses
import json
import typing
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from modelgen.config import _SECTIONS, SceneConfig, _convert
from modelgen.cycle_layout import default_params, layout_of
from modelgen.errors import NnvsicError
from modelgen.robots import ArmModel

Array = npt.NDArray[np.float64]

PARAM_SOURCES: dict[str, tuple[str, ...]] = {
    "scene.dt": ("dt",),
    "scene.t_ref": ("t_ref",),
    "scene.gravity": ("gravity",),
    "object.mass_estimate": ("mass",),
    "object.width_estimate": ("r1", "r2"),
    "object.grasp1_rpy": ("rot1",),
    "object.grasp2_rpy": ("rot2",),
    "hic.M": ("hic_M",),
    "hic.B": ("hic_B",),
    "hic.K": ("hic_K",),
    "hic.mu_x": ("mu_x",),
    "hic.mu_f": ("mu_f",),
    "hic.f_ed": ("f_ed",),
    "split.fe_deadband_force": ("fe_db_force",),
    "split.fe_deadband_torque": ("fe_db_torque",),
    "split.fe_accel": ("fe_accel",),
    "force.f_d": ("f_d",),
    "force.f_contact": ("f_contact",),
    "force.e_max": ("e_max",),
    "force.tangential_K": ("tan_K",),
    "cic.M": ("cic_M",),
    "cic.B": ("cic_B",),
    "cic.K": ("cic_K",),
    "vdic.M": ("vdic_M", "vdic_tau"),
    "vdic.B": ("vdic_B", "vdic_tau"),
    "vdic.sigma": ("vdic_sigma",),
    "vdic.phi_max": ("vdic_phi_max",),
    "vdic.hold_without_contact": ("vdic_gate",),
    "vdic.time_base": ("vdic_tau",),
    "vsic.M": ("vsic_M",),
    "vsic.B": ("vsic_B",),
    "vsic.lam": ("vsic_lam",),
    "vsic.K_max": ("vsic_K_max",),
    "vsic.law": ("vsic_sign", "vsic_target"),
    "vsic.depth": ("vsic_depth",),
    "vsic.hold_without_contact": ("vsic_gate",),
    "nnvsic.M": ("nn_M",),
    "nnvsic.B": ("nn_B",),
    "nnvsic.beta1": ("nn_beta1",),
    "nnvsic.beta2": ("nn_beta2",),
    "nnvsic.law": ("nn_sign", "nn_leak0", "nn_project", "nn_rate_c", "nn_rate_b", "nn_rate_w"),
    "nnvsic.inv_mass": ("nn_inv_mass",),
    "nnvsic.rate_c": ("nn_rate_c",),
    "nnvsic.rate_b": ("nn_rate_b",),
    "nnvsic.rate_w": ("nn_rate_w",),
    "nnvsic.hold_without_contact": ("nn_gate",),
    "nnvsic.error_term": ("nn_use_e",),
    "nnvsic.output": ("nn_k_out",),
    "nnvsic.e_scale": ("nn_e_scale",),
    "nnvsic.f_scale": ("nn_f_scale",),
    "nnvsic.b_min": ("nn_b_min",),
    "nnvsic.w_max": ("nn_w_max",),
    "nnvsic.c_max": ("nn_c_max",),
    "nnvsic.k_eps": ("nn_k_eps",),
    "nnvsic.w0": ("nn_theta0",),
    "nnvsic.b0": ("nn_theta0",),
    "nnvsic.c_span": ("nn_theta0",),
    "ik.damping": ("ik_damping",),
    "ik.gain": ("ik_gain",),
    "ik.k_null": ("ik_k_null",),
    "ik.q_margin": ("q_lo1", "q_hi1", "q_lo2", "q_hi2"),
    "arm1.q_rest": ("q_rest1",),
    "arm2.q_rest": ("q_rest2",),
}
"""Each scene field that feeds the params vector, and the blocks it sets (every block has
one; tests/test_param_names.py checks both directions against default_params)."""

TRANSFORMED = {"object.grasp1_rpy", "object.grasp2_rpy"}
"""Fields whose value the block holds transformed (roll-pitch-yaw to a rotation matrix)."""

SCENARIO_SET = {"force.f_d": "--force", "object.width_estimate": "--width-estimate",
                "object.mass_estimate": "--set mass_estimate=KG"}
"""Fields the simulator's scenario tells the controller itself: the flag that sets them."""


def _identity_blocks() -> dict[str, str]:
    """Blocks set by exactly one field, with the field's value unchanged."""
    out = {}
    for name, blocks in PARAM_SOURCES.items():
        section, key = name.split(".")
        if len(blocks) != 1 or section.startswith("arm"):
            continue
        tp = typing.get_type_hints(_SECTIONS[section])[key]
        if tp is float or typing.get_origin(tp) is tuple:
            sources = [n for n, b in PARAM_SOURCES.items() if blocks[0] in b]
            if sources == [name] and name not in SCENARIO_SET and name not in TRANSFORMED:
                out[blocks[0]] = name
    return out


DEPRECATED: dict[str, str] = _identity_blocks()
"""Old ``--param`` names (params blocks) that still work, with the TOML name to use."""


def valid_names() -> list[str]:
    """The names ``--param`` takes, in schema order."""
    return list(PARAM_SOURCES)


def source_of(block: str) -> list[str]:
    """The scene fields that set params block ``block``."""
    return [name for name, blocks in PARAM_SOURCES.items() if block in blocks]


@dataclass(frozen=True)
class Resolved:
    """What one ``--param NAME=VALUE`` sets.

    Attributes
    ----------
    blocks
        New values of params blocks by block name (arrays of the block's size).
    note
        A one-line deprecation to print ("" when the name is current).
    """

    blocks: dict[str, Array]
    note: str = ""


def _value(raw: str) -> Any:
    try:
        return json.loads(raw)
    except json.JSONDecodeError:
        return raw  # a choice such as law=paper_exact


def resolve(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel], name: str, raw: str) -> Resolved:
    """The params blocks that ``--param name=raw`` sets, for scene ``cfg``.

    Raises
    ------
    NnvsicError
        One line: an unknown name (listing the valid ones), a field the scenario sets, a value
        the schema refuses.
    """
    note = ""
    if name not in PARAM_SOURCES and name in DEPRECATED:
        new = DEPRECATED[name]
        note = f"--param {name} is deprecated: its name is {new} (as in the scene TOML)"
        name = new
    if name not in PARAM_SOURCES:
        lay = layout_of(cfg, arms).params
        scenario = [n for n in source_of(name) if n in SCENARIO_SET]
        if name in lay.offsets and scenario:
            raise NnvsicError(f"--param {name}: the simulator's scenario tells the controller "
                              f"this value ({scenario[0]}): use {SCENARIO_SET[scenario[0]]}")
        if name in lay.offsets:
            raise NnvsicError(f"--param {name}: that block is set by "
                              f"{' and '.join(source_of(name))}: use --param "
                              f"{source_of(name)[0]}=VALUE")
        raise NnvsicError(f"--param: unknown name '{name}' (valid: {', '.join(valid_names())})")
    if name in SCENARIO_SET:
        raise NnvsicError(f"--param {name}: the simulator's scenario tells the controller this "
                          f"value: use {SCENARIO_SET[name]}")
    section, key = name.split(".")
    where = f"--param {name}"
    value = _value(raw)
    lay = layout_of(cfg, arms).params
    if section in ("arm1", "arm2"):
        arm = arms[int(section[-1]) - 1]
        q = _convert(value, tuple[float, ...], {"len": arm.n}, where)
        return Resolved({PARAM_SOURCES[name][0]: np.array(q, dtype=float)}, note)
    sec_cls = _SECTIONS[section]
    f = {x.name: x for x in dataclasses.fields(sec_cls)}[key]
    tp = typing.get_type_hints(sec_cls)[key]
    if tp is float and isinstance(value, list) and len(value) == 1:
        value = value[0]  # a one-value block written as a list (the old --param did)
    v = _convert(value, tp, f.metadata, where)
    changed = dataclasses.replace(cfg, **{section: dataclasses.replace(getattr(cfg, section),
                                                                       **{key: v})})
    values = lay.unpack(default_params(changed, arms))
    return Resolved({b: values[b] for b in PARAM_SOURCES[name]}, note)


def resolve_all(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel],
                items: Iterable[tuple[str, str]]) -> tuple[dict[str, Array], list[str]]:
    """Every ``--param``: the blocks they set (later ones win) and the deprecation lines."""
    blocks: dict[str, Array] = {}
    notes = []
    for name, raw in items:
        r = resolve(cfg, arms, name, raw)
        blocks.update(r.blocks)
        if r.note:
            notes.append(r.note)
    return blocks, notes


def names_markdown() -> str:
    """docs/params.md: each TOML name, the params blocks and C macros it sets."""
    lines = ["# Controller parameter names", "",
             "Generated from `modelgen/param_names.py` by `make docs`; do not edit.", "",
             "One name per parameter: the scene TOML's `[section] field` is `--param "
             "section.field=VALUE` (the same schema checks it, and the runtime gets what "
             "`generate` would compute from it), and sets the blocks of the runtime's params "
             "vector below (`nnvsic_params.cycle[NNVSIC_PARAM_<BLOCK>]`; the generated "
             "`nnvsic_model.h` names the field of each macro). Old `--param` names in the "
             "last column still work and print one line of deprecation.", "",
             "| TOML / `--param` | C macros | deprecated `--param` |", "| --- | --- | --- |"]
    old = {v: k for k, v in DEPRECATED.items()}
    for name, blocks in PARAM_SOURCES.items():
        section, key = name.split(".")
        macros = ", ".join(f"`NNVSIC_PARAM_{b.upper()}`" for b in blocks)
        dep = f"`{old[name]}`" if name in old else ""
        lines.append(f"| `[{section}] {key}` = `{name}` | {macros} | {dep} |")
    lines.append("")
    lines.append("`force.f_d`, `object.width_estimate` and `object.mass_estimate` are what "
                 "the simulator's scenario tells the controller: `simulate` sets them with "
                 "`--force`, `--width-estimate` and `--set mass_estimate=KG`.")
    lines.append("")
    return "\n".join(lines)
