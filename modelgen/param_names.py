"""One name per controller parameter: the scene TOML's ``section.field``, for ``--param`` too.

Every block of the cycle's params vector (``NNVSIC_PARAM_<BLOCK>`` in C) is computed from one
field of the scene config (:data:`PARAM_SOURCES`), and that field's TOML name is the name
``--param`` takes: ``--param nnvsic.B=5000`` sets what ``[nnvsic] B = 5000`` would, checked by
the same schema, through the same conversion (:func:`modelgen.cycle_layout.default_params`),
without regeneration. Each block is named after its field, ``<section>_<field>`` (``nnvsic_B``,
C macro ``NNVSIC_PARAM_NNVSIC_B``), or ``<section>_<what>`` when several fields or a transformed
value feed it (:func:`block_name`, :func:`derived_blocks`; docs/params.md states the scheme).
The old block names (``nn_B``, :data:`RENAMED`) and the block names themselves still work
where the value passes unchanged, with a one-line deprecation (:data:`DEPRECATED`); the others
are refused with one line naming the field.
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

from modelgen.config import SECTIONS, SceneConfig, convert_value
from modelgen.cycle_layout import default_params, layout_of
from modelgen.errors import NnvsicError
from modelgen.robots import ArmModel

Array = npt.NDArray[np.float64]

PARAM_SOURCES: dict[str, tuple[str, ...]] = {
    "scene.dt": ("scene_dt",),
    "scene.t_ref": ("scene_t_ref", "vdic_tau"),  # vdic_tau is t_ref with time_base "sample"
    "scene.gravity": ("scene_gravity",),
    "object.mass_estimate": ("object_mass_estimate",),
    "object.width_estimate": ("object_r1", "object_r2"),
    "object.grasp1_rpy": ("object_rot1",),
    "object.grasp2_rpy": ("object_rot2",),
    "hic.M": ("hic_M",),
    "hic.B": ("hic_B",),
    "hic.K": ("hic_K",),
    "hic.mu_x": ("hic_mu_x",),
    "hic.mu_f": ("hic_mu_f",),
    "hic.f_ed": ("hic_f_ed",),
    "split.fe_deadband_force": ("split_fe_deadband_force",),
    "split.fe_deadband_torque": ("split_fe_deadband_torque",),
    "split.fe_accel": ("split_fe_accel",),
    "force.f_d": ("force_f_d",),
    "force.f_contact": ("force_f_contact",),
    "force.e_max": ("force_e_max",),
    "force.tangential_K": ("force_tangential_K",),
    "cic.M": ("cic_M",),
    "cic.B": ("cic_B",),
    "cic.K": ("cic_K",),
    "vdic.M": ("vdic_M", "vdic_tau"),
    "vdic.B": ("vdic_B", "vdic_tau"),
    "vdic.sigma": ("vdic_sigma",),
    "vdic.phi_max": ("vdic_phi_max",),
    "vdic.hold_without_contact": ("vdic_hold_without_contact",),
    "vdic.time_base": ("vdic_tau",),
    "vsic.M": ("vsic_M",),
    "vsic.B": ("vsic_B",),
    "vsic.lam": ("vsic_lam",),
    "vsic.K_max": ("vsic_K_max",),
    "vsic.law": ("vsic_sign", "vsic_target"),
    "vsic.depth": ("vsic_depth",),
    "vsic.hold_without_contact": ("vsic_hold_without_contact",),
    "nnvsic.M": ("nnvsic_M",),
    "nnvsic.B": ("nnvsic_B",),
    "nnvsic.beta1": ("nnvsic_beta1",),
    "nnvsic.beta2": ("nnvsic_beta2",),
    "nnvsic.law": ("nnvsic_sign", "nnvsic_leak0", "nnvsic_project", "nnvsic_rate_c",
                   "nnvsic_rate_b", "nnvsic_rate_w"),
    "nnvsic.inv_mass": ("nnvsic_inv_mass",),
    "nnvsic.rate_c": ("nnvsic_rate_c",),
    "nnvsic.rate_b": ("nnvsic_rate_b",),
    "nnvsic.rate_w": ("nnvsic_rate_w",),
    "nnvsic.hold_without_contact": ("nnvsic_hold_without_contact",),
    "nnvsic.error_term": ("nnvsic_error_term",),
    "nnvsic.output": ("nnvsic_output",),
    "nnvsic.e_scale": ("nnvsic_e_scale",),
    "nnvsic.f_scale": ("nnvsic_f_scale",),
    "nnvsic.b_min": ("nnvsic_b_min",),
    "nnvsic.w_max": ("nnvsic_w_max",),
    "nnvsic.c_max": ("nnvsic_c_max",),
    "nnvsic.k_eps": ("nnvsic_k_eps",),
    "nnvsic.w0": ("nnvsic_theta0",),
    "nnvsic.b0": ("nnvsic_theta0",),
    "nnvsic.c_span": ("nnvsic_theta0",),
    "ik.damping": ("ik_damping",),
    "ik.gain": ("ik_gain",),
    "ik.k_null": ("ik_k_null",),
    "ik.q_margin": ("ik_q_lo1", "ik_q_hi1", "ik_q_lo2", "ik_q_hi2"),
    "arm1.q_rest": ("arm1_q_rest",),
    "arm2.q_rest": ("arm2_q_rest",),
}
"""Each scene field that feeds the params vector, and the blocks it sets (every block has
one; tests/test_param_names.py checks both directions against default_params)."""

TRANSFORMED = {"object.grasp1_rpy", "object.grasp2_rpy", "object.width_estimate", "ik.q_margin",
               "vsic.law", "nnvsic.law"}
"""Fields whose blocks hold their value transformed: roll-pitch-yaw as a rotation matrix, the
width as two grasp offsets, the margin as joint limits, a law's choice as several switches."""

SCENARIO_SET = {"force.f_d": "--force", "object.width_estimate": "--width-estimate",
                "object.mass_estimate": "--set mass_estimate=KG"}
"""Fields the simulator's scenario tells the controller itself: the flag that sets them."""

RENAMED: dict[str, str] = {
    "dt": "scene_dt", "t_ref": "scene_t_ref", "gravity": "scene_gravity",
    "mass": "object_mass_estimate", "mu_x": "hic_mu_x", "mu_f": "hic_mu_f", "f_ed": "hic_f_ed",
    "fe_db_force": "split_fe_deadband_force", "fe_db_torque": "split_fe_deadband_torque",
    "fe_accel": "split_fe_accel", "r1": "object_r1", "r2": "object_r2", "rot1": "object_rot1",
    "rot2": "object_rot2", "f_d": "force_f_d", "f_contact": "force_f_contact",
    "e_max": "force_e_max", "tan_K": "force_tangential_K",
    "vdic_gate": "vdic_hold_without_contact", "vsic_gate": "vsic_hold_without_contact",
    "nn_M": "nnvsic_M", "nn_B": "nnvsic_B", "nn_beta1": "nnvsic_beta1",
    "nn_beta2": "nnvsic_beta2", "nn_sign": "nnvsic_sign", "nn_leak0": "nnvsic_leak0",
    "nn_project": "nnvsic_project", "nn_inv_mass": "nnvsic_inv_mass",
    "nn_use_e": "nnvsic_error_term", "nn_k_out": "nnvsic_output",
    "nn_rate_c": "nnvsic_rate_c", "nn_rate_b": "nnvsic_rate_b", "nn_rate_w": "nnvsic_rate_w",
    "nn_gate": "nnvsic_hold_without_contact", "nn_e_scale": "nnvsic_e_scale",
    "nn_f_scale": "nnvsic_f_scale", "nn_b_min": "nnvsic_b_min", "nn_w_max": "nnvsic_w_max",
    "nn_c_max": "nnvsic_c_max", "nn_k_eps": "nnvsic_k_eps", "nn_theta0": "nnvsic_theta0",
    "q_rest1": "arm1_q_rest", "q_rest2": "arm2_q_rest", "q_lo1": "ik_q_lo1",
    "q_hi1": "ik_q_hi1", "q_lo2": "ik_q_lo2", "q_hi2": "ik_q_hi2",
}
"""The params blocks' names before they took the TOML names (old name -> block): still read
where users typed them (``--param``, ``configure_controller``), with one line of deprecation."""


def block_name(field: str) -> str:
    """The params block of TOML field ``section.field`` that holds its value: ``section_field``.

    The naming scheme (docs/params.md): a block that holds one field's value (a number or
    vector as it is, a switch as 1/0, a choice as 1 for the option its doc names) is called
    ``<section>_<field>``; any other block (several fields, or a transformed value) is called
    ``<section>_<what>``, after the section of (one of) the fields that feed it.
    """
    return field.replace(".", "_")


def derived_blocks() -> dict[str, list[str]]:
    """The blocks named ``<section>_<what>`` by the scheme, with the fields that feed them."""
    out = {}
    for block in (b for blocks in PARAM_SOURCES.values() for b in blocks):
        src = source_of(block)
        if len(src) != 1 or src[0] in TRANSFORMED:
            out[block] = src
    return out


def _identity_blocks() -> dict[str, str]:
    """Block names (today's and the old ones) that ``--param`` still reads as their field.

    Those of blocks set by exactly one field with the field's value unchanged (a number or a
    vector): the block's value is what the field's would be, and the name reads as the field
    (which sets its other blocks too: ``vdic_M`` as ``vdic.M`` also sets ``vdic_tau``).
    """
    out = {}
    for name in PARAM_SOURCES:
        section, key = name.split(".")
        block = block_name(name)
        if section.startswith("arm") or block not in PARAM_SOURCES[name]:
            continue
        tp = typing.get_type_hints(SECTIONS[section])[key]
        if tp is float or typing.get_origin(tp) is tuple:
            sources = [n for n, blocks in PARAM_SOURCES.items() if block in blocks]
            if sources == [name] and name not in SCENARIO_SET and name not in TRANSFORMED:
                out[block] = name
    out.update({old: out[new] for old, new in RENAMED.items() if new in out})
    return out


DEPRECATED: dict[str, str] = _identity_blocks()
"""Block names (``nn_B``, ``nnvsic_B``) that ``--param`` still reads, with the TOML name to
use (``nnvsic.B``)."""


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


def _value(raw: Any) -> Any:
    """A ``--param`` text as JSON where it parses (else the text: a choice).

    Other values pass as they are (numpy arrays and tuples as lists, one value as a number).
    """
    if isinstance(raw, np.ndarray):
        return raw.tolist() if raw.size != 1 else float(raw.reshape(-1)[0])
    if isinstance(raw, tuple):
        return list(raw)
    if not isinstance(raw, str):
        return raw
    try:
        return json.loads(raw)
    except json.JSONDecodeError:
        return raw  # a choice such as law=paper_exact


def resolve(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel], name: str, raw: Any,
            flag: str = "--param") -> Resolved:
    """The params blocks that ``--param name=raw`` sets, for scene ``cfg``.

    ``raw`` is the text after ``=`` (read as JSON where it parses), or a value (a number, a
    list, a choice's text: :func:`modelgen.sim.loop.configure_controller`). ``flag`` names the
    caller in the messages.

    Raises
    ------
    NnvsicError
        One line: an unknown name (listing the valid ones), a field the scenario sets, a value
        the schema refuses.
    """
    note = ""
    if name not in PARAM_SOURCES and name in DEPRECATED:
        new = DEPRECATED[name]
        note = f"{flag} {name} is deprecated: its name is {new} (as in the scene TOML)"
        name = new
    if name not in PARAM_SOURCES:
        lay = layout_of(cfg, arms).params
        block = RENAMED.get(name, name)
        scenario = [n for n in source_of(block) if n in SCENARIO_SET]
        if block in lay.offsets and scenario:
            raise NnvsicError(f"{flag} {name}: the simulator's scenario tells the controller "
                              f"this value ({scenario[0]}): use {SCENARIO_SET[scenario[0]]}")
        if block in lay.offsets:
            raise NnvsicError(f"{flag} {name}: that block is set by "
                              f"{' and '.join(source_of(block))}: use {flag} "
                              f"{source_of(block)[0]}=VALUE")
        raise NnvsicError(f"{flag}: unknown name '{name}' (valid: {', '.join(valid_names())})")
    if name in SCENARIO_SET:
        raise NnvsicError(f"{flag} {name}: the simulator's scenario tells the controller this "
                          f"value: use {SCENARIO_SET[name]}")
    section, key = name.split(".")
    where = f"{flag} {name}"
    value = _value(raw)
    lay = layout_of(cfg, arms).params
    if section in ("arm1", "arm2"):
        arm = arms[int(section[-1]) - 1]
        q = convert_value(value, tuple[float, ...], {"len": arm.n}, where)
        return Resolved({PARAM_SOURCES[name][0]: np.array(q, dtype=float)}, note)
    sec_cls = SECTIONS[section]
    f = {x.name: x for x in dataclasses.fields(sec_cls)}[key]
    tp = typing.get_type_hints(sec_cls)[key]
    if tp is float and isinstance(value, list) and len(value) == 1:
        value = value[0]  # a one-value block written as a list (the old --param did)
    v = convert_value(value, tp, f.metadata, where)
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
    """docs/params.md: the naming scheme, each TOML name with its blocks and C macros."""
    lines = ["# Controller parameter names", "",
             "Generated from `modelgen/param_names.py` by `make docs`; do not edit.", "",
             "One name per parameter, from the TOML to C. The scene TOML's `[section] field` "
             "is `--param section.field=VALUE` and `configure_controller(params="
             "{\"section.field\": value})` (the same schema checks it, and the runtime gets "
             "what `generate` would compute from it). It sets the blocks of the runtime's "
             "params vector below, `nnvsic_params.cycle[NNVSIC_PARAM_<BLOCK>]` in C (the "
             "generated `nnvsic_model.h` names the fields of each macro). "
             "`configure_controller` also takes a block's own name (`nnvsic_sign`) and sets "
             "that block as it is: the way to set one switch of a law.", "",
             "## The scheme", "",
             "- A block that holds one field's value — a number or a vector as it is, a "
             "switch (`true`/`false`) as 1/0, a choice as 1 for the option the block's doc "
             "names — is called `<section>_<field>`: `[nnvsic] B` is the block `nnvsic_B`, the "
             "macro `NNVSIC_PARAM_NNVSIC_B`; `[split] fe_deadband_force` is "
             "`split_fe_deadband_force`.",
             "- Any other block — computed from several fields, or a transformed value (a "
             "rotation matrix from roll-pitch-yaw, grasp offsets from a width, joint limits "
             "with a margin, a law's switches) — is called `<section>_<what>`, after the "
             "section of the fields that feed it (of the law's, `vdic_tau`, when a scene "
             "field feeds it too); the second table lists them with their fields.",
             "- The macro is `NNVSIC_PARAM_` and the block's name in upper case "
             "(`NNVSIC_PARAM_<BLOCK>_N` its length); names that differ only in case are "
             "refused when the layout is built.", "",
             "tests/test_param_names.py fails when a block's name does not follow the scheme.",
             "", "## Every TOML name", "",
             "| TOML / `--param` | block: C macro | old block name |", "| --- | --- | --- |"]
    old = {v: k for k, v in RENAMED.items()}
    for name, blocks in PARAM_SOURCES.items():
        section, key = name.split(".")
        macros = ", ".join(f"`{b}`: `NNVSIC_PARAM_{b.upper()}`" for b in blocks)
        was = ", ".join(f"`{old[b]}`" for b in blocks if b in old)
        lines.append(f"| `[{section}] {key}` = `{name}` | {macros} | {was} |")
    lines += ["", "## Blocks named `<section>_<what>`", "",
              "| block | fed by |", "| --- | --- |"]
    for block, fields in derived_blocks().items():
        lines.append(f"| `{block}` | {', '.join(f'`{f}`' for f in fields)} |")
    lines += ["", "## Old names", "",
              "The blocks had shorter names before (the last column of the first table). "
              "Where a user could type them they still work and print one line of "
              "deprecation: `--param nn_B=5000` reads as `--param nnvsic.B=5000`, and so does "
              "the block's own name (`--param nnvsic_B=5000`), for every block that holds one "
              "number or vector field unchanged; `configure_controller(params={\"nn_B\": "
              "5000})` sets the block `nnvsic_B` with a `DeprecationWarning`. Other old names "
              "are refused with one line naming the field to use. In C the generated header "
              "keeps each old macro (and its `_N`) as an alias of the new one, so a firmware "
              "written against `NNVSIC_PARAM_Q_REST1` or `NNVSIC_PARAM_NN_B` still builds: "
              "they are `NNVSIC_PARAM_ARM1_Q_REST` and `NNVSIC_PARAM_NNVSIC_B`.", "",
              "`force.f_d`, `object.width_estimate` and `object.mass_estimate` are what "
              "the simulator's scenario tells the controller: `simulate` sets them with "
              "`--force`, `--width-estimate` and `--set mass_estimate=KG`.", ""]
    return "\n".join(lines)
