"""The generated tree: listed artefacts, stamps, byte reproducibility and drift of generated/."""

from __future__ import annotations

from pathlib import Path

import jinja2
import pytest

from modelgen.config import load_config
from modelgen.export.artefacts import ARTEFACTS, CASADI_FUNCTIONS
from modelgen.export.generate import (
    STAMP_MARK,
    TEMPLATE_DIR,
    _template_env,
    diff_tree,
    render_tree,
    write_tree,
)

REPO_ROOT = Path(__file__).resolve().parents[1]
GENERATED = REPO_ROOT / "generated"


@pytest.fixture(scope="module")
def fresh() -> dict[str, str]:
    return render_tree(load_config())


def test_generated_dir_is_up_to_date(fresh: dict[str, str]) -> None:
    """generated/ equals a fresh regeneration byte for byte; the diff says what is stale."""
    diff = diff_tree(fresh, GENERATED)
    assert diff == "", f"generated/ is stale, run `make generate`:\n{diff[:4000]}"


def test_generation_is_reproducible(fresh: dict[str, str], tmp_path: Path) -> None:
    again = render_tree(load_config())
    assert again == fresh
    write_tree(again, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(a.path for a in ARTEFACTS)
    assert diff_tree(fresh, tmp_path) == ""


def test_every_file_is_listed_and_stamped(fresh: dict[str, str]) -> None:
    assert sorted(fresh) == sorted(a.path for a in ARTEFACTS)
    assert sorted(p.name for p in GENERATED.iterdir()) == sorted(fresh)
    cfg = load_config()
    for name, text in fresh.items():
        head = "\n".join(text.splitlines()[:8])
        assert STAMP_MARK in head and "DO NOT EDIT" in head, name
        assert cfg.digest in head, name


def test_every_template_is_used() -> None:
    used = {a.source for a in ARTEFACTS if not a.source.startswith("casadi")}
    on_disk = {p.name for p in TEMPLATE_DIR.glob("*.j2")}
    assert used <= on_disk
    assert on_disk - used <= {"example_main.c.j2"}  # rendered by other targets, if any


def test_header_holds_dimensions_and_work_sizes(fresh: dict[str, str]) -> None:
    header = fresh["nnvsic_model.h"]
    assert "#define NNVSIC_NQ1 9" in header
    assert "#define NNVSIC_NQ2 9" in header
    for f in CASADI_FUNCTIONS:
        assert f"#define {f.name.upper()}_SZ_W " in header
        assert f"int {f.name}(" in fresh["nnvsic_casadi.h"]


def test_diff_reports_a_hand_edit(fresh: dict[str, str], tmp_path: Path) -> None:
    write_tree(fresh, tmp_path)
    edited = tmp_path / "nnvsic_model.h"
    edited.write_text(edited.read_text().replace("NNVSIC_NQ1 9", "NNVSIC_NQ1 8"))
    (tmp_path / "stray.c").write_text("int x;\n")
    diff = diff_tree(fresh, tmp_path)
    assert "-#define NNVSIC_NQ1 8" in diff and "+#define NNVSIC_NQ1 9" in diff
    assert "stray.c" in diff


def test_a_missing_template_value_is_an_error() -> None:
    env = _template_env()
    with pytest.raises(jinja2.UndefinedError):
        env.get_template("nnvsic_model.h.j2").render(scene="x")


def test_other_config_goes_to_out_dir(tmp_path: Path) -> None:
    from modelgen.cli import main

    cfg_path = REPO_ROOT / "modelgen" / "data" / "configs" / "panda.toml"
    assert main(["generate", "--config", str(cfg_path), "--out", str(tmp_path)]) == 0
    header = (tmp_path / "nnvsic_model.h").read_text()
    assert "#define NNVSIC_NQ1 7" in header
    assert main(["generate", "--config", str(cfg_path), "--out", str(tmp_path), "--check"]) == 0


def test_header_layout_offsets_match_the_layout(fresh: dict[str, str]) -> None:
    """Every block of state, params and diag has its offset and length in the header."""
    import re

    from modelgen.cycle_layout import layout_of
    from modelgen.robots import build_scene

    cfg = load_config()
    lay = layout_of(cfg, build_scene(cfg))
    macros = dict(re.findall(r"^#define (NNVSIC_\w+) (\d+)", fresh["nnvsic_model.h"], re.M))
    for layout, prefix in ((lay.state, "STATE"), (lay.params, "PARAM"), (lay.diag, "DIAG")):
        assert int(macros[f"NNVSIC_{prefix}_SIZE"]) == layout.size
        for f in layout.fields:
            name = f"NNVSIC_{prefix}_{f.name.upper()}"
            assert int(macros[name]) == layout.offsets[f.name], name
            assert int(macros[name + "_N"]) == f.size, name
