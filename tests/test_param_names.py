"""One name per controller parameter (modelgen.param_names): TOML, --param and the C header."""

from __future__ import annotations

import dataclasses
import shutil
import subprocess
import typing
from pathlib import Path

import numpy as np
import pytest

from modelgen.cli import main
from modelgen.config import SECTIONS, load_config
from modelgen.cycle_layout import default_params, layout_of
from modelgen.errors import NnvsicError
from modelgen.param_names import (
    DEPRECATED,
    PARAM_SOURCES,
    RENAMED,
    TRANSFORMED,
    block_name,
    derived_blocks,
    names_markdown,
    resolve,
    source_of,
)
from modelgen.robots import build_scene

REPO = Path(__file__).resolve().parents[1]
CFG = load_config()
ARMS = build_scene(CFG)
LAY = layout_of(CFG, ARMS).params
BASE = LAY.unpack(default_params(CFG, ARMS))


def _other(name: str) -> str:
    """A valid value of field ``name`` other than the default scene's, as --param text."""
    section, key = name.split(".")
    if section.startswith("arm"):
        q = ARMS[int(section[-1]) - 1].q_rest + 0.01
        return "[" + ", ".join(repr(float(x)) for x in q) + "]"
    cls = SECTIONS[section]
    f = {x.name: x for x in dataclasses.fields(cls)}[key]
    tp = typing.get_type_hints(cls)[key]
    v = getattr(getattr(CFG, section), key)
    if tp is bool:
        return "false" if v else "true"
    if tp is str:
        return next(c for c in f.metadata["choices"] if c != v)
    if typing.get_origin(tp) is tuple:
        return "[" + ", ".join(repr(float(x) * 0.9 + 0.01) for x in v) + "]"
    hi = f.metadata.get("max")
    new = float(v) * 0.9 + 0.001 if hi is not None else float(v) * 1.1 + 0.001
    return repr(new)


def test_every_params_block_has_a_scene_name() -> None:
    covered = {b for blocks in PARAM_SOURCES.values() for b in blocks}
    assert covered == set(LAY.offsets)


@pytest.mark.parametrize("name", sorted(set(PARAM_SOURCES) - {"force.f_d",
                                                               "object.width_estimate",
                                                               "object.mass_estimate"}))
def test_a_name_sets_exactly_its_blocks(name: str) -> None:
    """A changed value changes the listed blocks, and only them, as generate would."""
    cfg, base = CFG, BASE
    if name == "scene.t_ref":  # feeds vdic_tau only when VDIC's time base is the sample
        cfg = dataclasses.replace(CFG, vdic=dataclasses.replace(CFG.vdic, time_base="sample"))
        base = LAY.unpack(default_params(cfg, ARMS))
    r = resolve(cfg, ARMS, name, _other(name))
    assert set(r.blocks) == set(PARAM_SOURCES[name])
    for block, value in r.blocks.items():
        assert not np.array_equal(value, base[block]), block
    # and no block outside the listed ones moves (generate's whole params vector)
    section, key = name.split(".")
    if not section.startswith("arm"):
        v = _value_of(_other(name))
        sec = getattr(cfg, section)
        tp = typing.get_type_hints(type(sec))[key]
        if tp is float and isinstance(v, list):
            v = v[0]
        changed = dataclasses.replace(cfg, **{section: dataclasses.replace(
            sec, **{key: tuple(v) if isinstance(v, list) else v})})
        moved = {b for b, x in LAY.unpack(default_params(changed, ARMS)).items()
                 if not np.array_equal(x, base[b])}
        assert moved <= set(PARAM_SOURCES[name]), moved
    # the default value gives back the default blocks (the same conversion as generate)
    section, key = name.split(".")
    if not section.startswith("arm"):
        import json

        v = getattr(getattr(CFG, section), key)
        text = v if isinstance(v, str) else json.dumps(list(v) if isinstance(v, tuple) else v)
        same = resolve(CFG, ARMS, name, text)
        for block, value in same.blocks.items():
            np.testing.assert_array_equal(value, BASE[block])


def test_old_names_are_deprecated_and_mean_the_same() -> None:
    assert DEPRECATED["nn_B"] == "nnvsic.B" and DEPRECATED["ik_k_null"] == "ik.k_null"
    assert DEPRECATED["nnvsic_B"] == "nnvsic.B"  # the block's own name too
    new = resolve(CFG, ARMS, "nnvsic.B", "5000")
    assert not new.note
    for typed in ("nn_B", "nnvsic_B"):
        old = resolve(CFG, ARMS, typed, "5000")
        assert old.note.startswith(f"--param {typed} is deprecated: its name is nnvsic.B")
        assert "\n" not in old.note
        np.testing.assert_array_equal(old.blocks["nnvsic_B"], new.blocks["nnvsic_B"])
    for typed in ("nn_sign", "nnvsic_sign"):  # derived from nnvsic.law: refused with that name
        assert typed not in DEPRECATED
        with pytest.raises(NnvsicError, match="set by nnvsic.law: use --param nnvsic.law="):
            resolve(CFG, ARMS, typed, "1")
    with pytest.raises(NnvsicError, match="scenario tells the controller this value "
                                          r"\(force.f_d\): use --force"):
        resolve(CFG, ARMS, "f_d", "15")  # the old name of force_f_d


def test_every_old_name_names_a_block() -> None:
    assert set(RENAMED.values()) <= set(LAY.offsets)
    assert not set(RENAMED) & set(LAY.offsets)  # an old name is never a block's name today


@pytest.mark.parametrize(("name", "raw", "expected"), [
    ("zeta", "1", "--param: unknown name 'zeta' (valid: scene.dt, "),
    ("nnvsic.B", "-1", "--param nnvsic.B: must be >= 0.0, got -1.0"),
    ("nnvsic.law", "exact", "--param nnvsic.law: must be one of descent, paper_exact"),
    ("hic.M", "[1, 2]", "--param hic.M: expected 6 numbers, got 2"),
    ("arm1.q_rest", "[0.1]", "--param arm1.q_rest: expected 9 numbers, got 1"),
    ("force.f_d", "15", "--param force.f_d: the simulator's scenario tells the controller"),
])
def test_mistakes_are_one_line(name: str, raw: str, expected: str) -> None:
    with pytest.raises(NnvsicError) as err:  # ConfigError is one
        resolve(CFG, ARMS, name, raw)
    assert str(err.value).startswith(expected) and "\n" not in str(err.value)


def test_cli_deprecation_and_error(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    base = ["simulate", "--object", "sponge", "--trajectory", "circle", "--method", "nnvsic",
            "--duration", "0.05", "--no-plots"]
    assert main([*base, "--param", "nn_B=5000", "--out", str(tmp_path / "a")]) == 0
    err = capsys.readouterr().err
    assert err.count("deprecated") == 1 and "its name is nnvsic.B" in err
    assert main([*base, "--param", "nnvsic.B=5000", "--out", str(tmp_path / "b")]) == 0
    assert "deprecated" not in capsys.readouterr().err
    try:
        rc = main([*base, "--param", "nn_Bee=1", "--out", str(tmp_path / "c")])
    except SystemExit as exc:  # pragma: no cover - argparse errors exit
        rc = int(exc.code or 0)
    lines = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and "valid: scene.dt" in lines[0]
    assert not (tmp_path / "c").exists()


def test_params_page_and_header_name_the_field() -> None:
    assert (REPO / "docs" / "params.md").read_text() == names_markdown()
    header = (REPO / "generated" / "nnvsic_model.h").read_text()
    import re

    assert re.search(r"#define NNVSIC_PARAM_NNVSIC_B \d+ /\*\*< \[N s/m\] NNVSIC damping "
                     r"\(from \[nnvsic\] B\) \*/", header)


def test_block_names_follow_the_scheme() -> None:
    """``<section>_<field>`` for a block of one field's value, else ``<section>_<what>``."""
    derived = derived_blocks()
    fields = set(PARAM_SOURCES)
    for block in LAY.offsets:
        src = source_of(block)
        if block not in derived:  # one field, its value as it is (a switch 1/0, a choice's code)
            assert src == [src[0]] and src[0] not in TRANSFORMED
            assert block == block_name(src[0]), f"block {block} of {src[0]}: name it " \
                                                 f"{block_name(src[0])}"
            continue
        sections = {f.split(".")[0] for f in src}
        assert any(block.startswith(f"{s}_") for s in sections), (block, src)
        # a derived name never reads as the field name of another field
        others = {block_name(f) for f in fields - set(src)}
        assert block not in others, block
    # the derived blocks really are: several fields, a transformed one, or one of several
    assert all(len(src) > 1 or src[0] in TRANSFORMED for src in derived.values())


def _value_of(text: str) -> object:
    import json

    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


ROUND_TRIP = sorted(set(PARAM_SOURCES) - {"force.f_d", "object.width_estimate",
                                          "object.mass_estimate"})


@pytest.fixture(scope="module")
def twin_and_scenario() -> tuple[object, object]:
    from modelgen.sim.loop import make_controller
    from modelgen.sim.scenarios import make_scenario

    ctrl = make_controller("python", "nnvsic")
    return ctrl, make_scenario("plastic", scene=ctrl.cfg.object, scene_f_d=ctrl.cfg.force.f_d)


@pytest.mark.parametrize("name", ROUND_TRIP)
def test_every_field_round_trips_by_its_one_name(
        name: str, twin_and_scenario: tuple[object, object]) -> None:
    """--param, configure_controller and the C header take the same name for each field."""
    import re

    from modelgen.sim.loop import configure_controller

    ctrl, scen = twin_and_scenario
    text = _other(name)
    by_flag = resolve(CFG, ARMS, name, text)
    assert not by_flag.note
    configure_controller(ctrl, scen, {name: _value_of(text)})  # type: ignore[arg-type]
    got = LAY.unpack(ctrl.params)  # type: ignore[attr-defined]
    configure_controller(ctrl, scen)  # type: ignore[arg-type]
    header = (REPO / "generated" / "nnvsic_model.h").read_text()
    section, key = name.split(".")
    for block, value in by_flag.blocks.items():
        np.testing.assert_array_equal(got[block], value)
        macro = f"NNVSIC_PARAM_{block.upper()}"
        m = re.search(rf"#define {macro} (\d+) /\*\*< .*\(from [^)]*\[{section}\] {key}\b",
                      header)
        assert m is not None and int(m.group(1)) == LAY.offsets[block], macro
        if block not in derived_blocks():
            assert macro == f"NNVSIC_PARAM_{name.replace('.', '_').upper()}"


def test_configure_controller_reads_old_block_names_with_a_warning(
        twin_and_scenario: tuple[object, object]) -> None:
    from modelgen.sim.loop import configure_controller

    ctrl, scen = twin_and_scenario
    configure_controller(ctrl, scen, {"nnvsic.B": 5000.0})  # type: ignore[arg-type]
    by_toml = ctrl.params.copy()  # type: ignore[attr-defined]
    configure_controller(ctrl, scen, {"nnvsic_B": 5000.0})  # type: ignore[arg-type]
    np.testing.assert_array_equal(ctrl.params, by_toml)  # type: ignore[attr-defined]
    with pytest.warns(DeprecationWarning, match="controller parameter nn_B is deprecated: its "
                                                "name is nnvsic_B"):
        configure_controller(ctrl, scen, {"nn_B": 5000.0})  # type: ignore[arg-type]
    np.testing.assert_array_equal(ctrl.params, by_toml)  # type: ignore[attr-defined]
    with pytest.raises(NnvsicError, match="controller parameter nnvsic.B: must be >= 0.0"):
        configure_controller(ctrl, scen, {"nnvsic.B": -1.0})  # type: ignore[arg-type]
    with pytest.raises(NnvsicError, match="unknown controller parameter 'nn_Bee'"):
        configure_controller(ctrl, scen, {"nn_Bee": 1.0})  # type: ignore[arg-type]
    configure_controller(ctrl, scen)  # type: ignore[arg-type]


OLD_FLAG_NAMES = (
    "cic_B", "cic_K", "cic_M", "dt", "e_max", "f_contact", "f_ed", "fe_db_force",
    "fe_db_torque", "gravity", "hic_B", "hic_K", "hic_M", "ik_damping", "ik_gain", "ik_k_null",
    "mu_f", "mu_x", "nn_B", "nn_M", "nn_b_min", "nn_beta1", "nn_beta2", "nn_c_max",
    "nn_e_scale", "nn_f_scale", "nn_k_eps", "nn_w_max", "t_ref", "tan_K", "vdic_phi_max",
    "vdic_sigma", "vsic_B", "vsic_K_max", "vsic_M", "vsic_depth", "vsic_lam")
"""The block names ``--param`` read (with a deprecation) before the blocks took the TOML
names: each still reads, as the same field."""


@pytest.mark.parametrize("old", OLD_FLAG_NAMES)
def test_the_old_flag_names_still_read(old: str) -> None:
    field = DEPRECATED[old]
    text = _other(field)
    r = resolve(CFG, ARMS, old, text)
    assert r.note == (f"--param {old} is deprecated: its name is {field} (as in the scene "
                      f"TOML)")
    assert r.blocks.keys() == resolve(CFG, ARMS, field, text).blocks.keys()


@pytest.mark.parametrize("old", sorted(set(RENAMED) - set(OLD_FLAG_NAMES)))
def test_the_other_old_names_say_what_to_use(old: str) -> None:
    """An old block name that never read as a field is refused naming the field to use."""
    with pytest.raises(NnvsicError) as err:
        resolve(CFG, ARMS, old, "1")
    msg = str(err.value)
    assert "unknown name" not in msg and "\n" not in msg
    assert any(f in msg for f in source_of(RENAMED[old])), msg


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
def test_the_old_macro_names_still_build_and_mean_the_new_blocks(tmp_path: Path) -> None:
    """A firmware written against NNVSIC_PARAM_Q_REST1 (the design's contract) still builds.

    The generated header keeps every renamed block's old macro (and its _N) as an alias of
    the new one; a C program asserts each at compile time, with -Werror.
    """
    from modelgen.param_names import RENAMED

    repo = Path(__file__).resolve().parents[1]
    lines = ['#include "nnvsic.h"']
    for k, (old, new) in enumerate(sorted(RENAMED.items())):
        for suffix in ("", "_N"):
            a, b = f"NNVSIC_PARAM_{old.upper()}{suffix}", f"NNVSIC_PARAM_{new.upper()}{suffix}"
            lines.append(f"typedef char alias_{k}{suffix}[({a}) == ({b}) ? 1 : -1];")
    assert "NNVSIC_PARAM_Q_REST1" in "\n".join(lines)
    src = tmp_path / "old_names.c"
    src.write_text("\n".join(lines) + "\nint main(void) { return 0; }\n")
    subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-Wno-unused-local-typedefs",
                    f"-I{repo / 'runtime' / 'include'}", f"-I{repo / 'generated'}",
                    "-fsyntax-only", str(src)], check=True, capture_output=True, text=True)
