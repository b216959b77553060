"""One name per controller parameter (modelgen.param_names): TOML, --param and the C header."""

from __future__ import annotations

import dataclasses
import typing
from pathlib import Path

import numpy as np
import pytest

from modelgen.cli import main
from modelgen.config import _SECTIONS, load_config
from modelgen.cycle_layout import default_params, layout_of
from modelgen.errors import NnvsicError
from modelgen.param_names import DEPRECATED, PARAM_SOURCES, names_markdown, resolve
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
    cls = _SECTIONS[section]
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
    r = resolve(CFG, ARMS, name, _other(name))
    assert set(r.blocks) == set(PARAM_SOURCES[name])
    for block, value in r.blocks.items():
        assert not np.array_equal(value, BASE[block]), block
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
    old = resolve(CFG, ARMS, "nn_B", "5000")
    new = resolve(CFG, ARMS, "nnvsic.B", "5000")
    assert old.note.startswith("--param nn_B is deprecated: its name is nnvsic.B")
    assert not new.note
    np.testing.assert_array_equal(old.blocks["nn_B"], new.blocks["nn_B"])
    assert "nn_sign" not in DEPRECATED  # derived from nnvsic.law: refused with that name
    with pytest.raises(NnvsicError, match="set by nnvsic.law: use --param nnvsic.law="):
        resolve(CFG, ARMS, "nn_sign", "1")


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

    assert re.search(r"#define NNVSIC_PARAM_NN_B \d+ /\*\*< \[N s/m\] NNVSIC damping "
                     r"\(from \[nnvsic\] B\) \*/", header)
