"""The generated tree: listed artefacts, stamps, byte reproducibility and drift of generated/."""

from __future__ import annotations

from pathlib import Path

import jinja2
import pytest

from modelgen.config import load_config
from modelgen.cycle_layout import METHODS
from modelgen.errors import NnvsicError
from modelgen.export.artefacts import ARTEFACTS, CASADI_FUNCTIONS, selected_functions
from modelgen.export.generate import (
    MANIFEST,
    STAMP_MARK,
    TEMPLATE_DIR,
    _template_env,
    diff_tree,
    drop_null_checks,
    normalise_methods,
    render_tree,
    write_tree,
)
from modelgen.robots import build_scene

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
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [MANIFEST, *(a.path for a in ARTEFACTS)])
    assert diff_tree(fresh, tmp_path) == ""


def test_every_file_is_listed_and_stamped(fresh: dict[str, str]) -> None:
    assert sorted(fresh) == sorted(a.path for a in ARTEFACTS)
    assert sorted(p.name for p in GENERATED.iterdir() if p.name != MANIFEST) == sorted(fresh)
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
    cfg = load_config()
    emitted = selected_functions(cfg, build_scene(cfg), METHODS)
    for f in emitted:
        assert f"#define {f.name.upper()}_SZ_W " in header
        assert f"int {f.name}(" in fresh["nnvsic_casadi.h"]
    # the 9-DOF arms share one joint stage; nothing else is emitted (no cycle, no IK)
    assert {f.name for f in CASADI_FUNCTIONS} - {f.name for f in emitted} == {"nnvsic_joint_arm2"}
    assert "#define NNVSIC_JOINT_ARM2_IS_ARM1 1" in header
    for name in ("nnvsic_joint_arm2", "nnvsic_ik_arm", "nnvsic_cycle_", "nnvsic_grasp_split"):
        assert f"int {name}" not in fresh["nnvsic_casadi.h"], name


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


def test_one_method_build_holds_that_law_only() -> None:
    """--methods nnvsic: its law stage, the shared stages, stable method numbers."""
    files = render_tree(load_config(), methods="nnvsic")
    header, protos = files["nnvsic_model.h"], files["nnvsic_casadi.h"]
    for m, index in zip(METHODS, range(4), strict=True):
        assert f"#define NNVSIC_METHOD_{m.upper()} {index}\n" in header
        assert (f"#define NNVSIC_HAS_METHOD_{m.upper()} 1" in header) == (m == "nnvsic")
        assert (f"int nnvsic_law_{m}(" in protos) == (m == "nnvsic")
    assert "#define NNVSIC_N_METHODS 4\n" in header
    assert "#define NNVSIC_N_METHODS_BUILT 1\n" in header
    for shared in ("nnvsic_fk_arm1", "nnvsic_fk_arm2", "nnvsic_object", "nnvsic_joint_arm1"):
        assert f"int {shared}(" in protos
    assert "NNVSIC_METHOD_NNVSIC)" in files["example_main.c"]
    cic = render_tree(load_config(), methods=["cic"])
    assert "NNVSIC_METHOD_CIC)" in cic["example_main.c"]  # the example runs a built method


def test_methods_are_normalised_and_checked() -> None:
    assert normalise_methods(None) == METHODS
    assert normalise_methods("NNVSIC, cic,cic") == ("cic", "nnvsic")
    assert normalise_methods(["vsic", "vdic"]) == ("vdic", "vsic")
    bad: str | list[str]
    for bad in ("", "cic,", "foo", "cic,nnvsic-paper", []):
        with pytest.raises(NnvsicError, match="--methods"):
            normalise_methods(bad)


def test_generate_refuses_an_unknown_method(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                            ) -> None:
    from modelgen.cli import main

    out = tmp_path / "gen"
    assert main(["generate", "--methods", "cic,foo", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["nnvsic: error: --methods: unknown method foo (known: cic, vdic, vsic, "
                   "nnvsic)"]
    assert not out.exists()  # nothing half-written
    assert main(["generate", "--methods", "vsic", "--out", str(out)]) == 0
    assert "#define NNVSIC_HAS_METHOD_VSIC 1" in (out / "nnvsic_model.h").read_text()
    assert main(["generate", "--methods", "vsic", "--out", str(out), "--check"]) == 0
    assert main(["generate", "--out", str(out), "--check"]) == 2  # all four differ


def test_generated_code_has_no_null_tests(fresh: dict[str, str]) -> None:
    """drop_null_checks removed every per-element NULL test, in both precisions."""
    import re

    for name in ("nnvsic_casadi.c", "nnvsic_casadi_f32.c"):
        assert not re.search(r"arg\[\d+\]\?|res\[\d+\]!=0", fresh[name]), name
        assert "=arg[0][0];" in fresh[name] and "res[0][0]=" in fresh[name]
    casadi_text = "  a1=arg[2]? arg[2][5] : 0;\n  if (res[1]!=0) res[1][3]=a1;\n"
    assert drop_null_checks(casadi_text) == "  a1=arg[2][5];\n  res[1][3]=a1;\n"
    with pytest.raises(ValueError, match="unexpected CasADi code"):
        drop_null_checks("  if (res[1]!=0) casadi_copy(w, 3, res[1]);\n")
