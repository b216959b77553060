"""The docs stand alone: generated parts up to date, the paper cited, links and examples valid."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from modelgen.cli import synopsis
from modelgen.contract import STATUS_NAMES
from modelgen.docs import SYNOPSIS_BEGIN, SYNOPSIS_END, readme_with_synopsis, with_ranges

REPO = Path(__file__).resolve().parents[1]
DOCS = sorted((REPO / "docs").glob("*.md"))
PAPER_TITLE = ("Neural network-based variable stiffness impedance control for internal/external "
               "forces tracking of dual-arm manipulators under uncertainties")
PAPER_AUTHORS = "Yufei Zhou, Zhongcan Li, Yanhui Li, Mingchao Zhu"


def _flat(text: str) -> str:
    return " ".join(text.split())


def test_readme_synopsis_is_generated_from_the_parsers() -> None:
    """README's synopsis equals what `make docs` writes from whatever parsers exist now."""
    readme = (REPO / "README.md").read_text()
    assert readme_with_synopsis(readme, synopsis()) == readme, "run `make docs`"
    block = readme[readme.index(SYNOPSIS_BEGIN):readme.index(SYNOPSIS_END)]
    import argparse

    from modelgen.cli import build_parser

    subs = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    for name in subs[0].choices:
        assert f"\nnnvsic {name}" in block, name


def test_synopsis_markers_are_required() -> None:
    with pytest.raises(ValueError, match="markers"):
        readme_with_synopsis("# no markers\n", "nnvsic x\n")
    text = f"a\n{SYNOPSIS_BEGIN}\nold\n{SYNOPSIS_END}\nb\n"
    assert readme_with_synopsis(text, "nnvsic x\n") == (
        f"a\n{SYNOPSIS_BEGIN}\n```sh\nnnvsic x\n```\n{SYNOPSIS_END}\nb\n")


def _project_texts() -> list[Path]:
    files = [REPO / "README.md", REPO / "Makefile", *DOCS]
    for folder, pattern in (("modelgen", "*.py"), ("templates", "*"), ("runtime", "*"),
                            ("tools", "*"), ("firmware", "*"), ("bench", "*")):
        files += [p for p in (REPO / folder).rglob(pattern) if p.is_file()]
    return [p for p in files if "__pycache__" not in p.parts and p.suffix != ".png"]


def test_nothing_cites_a_path_outside_the_repository() -> None:
    """A clone has no ../shared/ and no DESIGN.md: the docs and the code never point there."""
    bad = re.compile(r"\.\./shared|DESIGN\.md|000_1e59bd0c2872cb45")
    hits = [f"{p.relative_to(REPO)}:{n}" for p in _project_texts()
            for n, line in enumerate(p.read_text(errors="replace").splitlines(), 1)
            if bad.search(line)]
    assert hits == []


@pytest.mark.parametrize("path", ["README.md", "docs/paper.md", "docs/design.md",
                                  "modelgen/experiments/paper_tables.py"])
def test_the_paper_is_cited_by_title_and_authors(path: str) -> None:
    text = _flat((REPO / path).read_text())
    assert PAPER_TITLE in text and PAPER_AUTHORS in text


def test_relative_links_of_the_docs_resolve() -> None:
    for page in [REPO / "README.md", *DOCS]:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text()):
            if "://" in target:
                continue
            assert (page.parent / target).exists(), f"{page.name}: {target}"


def test_firmware_page_explains_every_status() -> None:
    text = (REPO / "docs" / "firmware.md").read_text()
    table = text[text.index("## 5."):text.index("## 6.")]
    for code, name in STATUS_NAMES.items():
        assert f"`{name}` ({str(code).replace('-', '−')})" in table, name


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
@pytest.mark.parametrize("flags", [[], ["-DNNVSIC_FLOAT32", "-Dcasadi_real=float"]])
def test_the_firmware_loop_of_the_docs_compiles(flags: list[str], tmp_path: Path) -> None:
    """Section 4's loop, against the checkout's headers, in double and in float32."""
    text = (REPO / "docs" / "firmware.md").read_text()
    section = text[text.index("## 4."):text.index("## 5.")]
    code = re.findall(r"```c\n(.*?)```", section, re.S)
    assert len(code) == 1
    (tmp_path / "loop.c").write_text(code[0])
    subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion",
                    "-Wdouble-promotion", "-Werror", "-fsyntax-only", *flags,
                    f"-I{REPO / 'runtime' / 'include'}", f"-I{REPO / 'generated'}",
                    str(tmp_path / "loop.c")], check=True)


def test_readme_states_the_machine_of_its_times() -> None:
    text = _flat((REPO / "README.md").read_text())
    assert "the machine of every measurement in this README: a 2-core x86-64" in text
    assert "Measured on the machine above" in text


def test_runtime_md_lists_the_parameter_ranges_of_the_code() -> None:
    """docs/runtime.md's table of ranges is the one of modelgen/param_ranges.py."""
    text = (REPO / "docs" / "runtime.md").read_text()
    assert with_ranges(text) == text, "run `make docs`"


def test_firmware_guide_states_the_code_s_joint_order_and_arm_index() -> None:
    """docs/firmware.md says what nnvsic_model.h and the API do.

    q in Pinocchio's depth-first order (not the URDF file's), and C arm indices 0 and 1 (it
    said "the URDF's joint order").
    """
    guide = (REPO / "docs" / "firmware.md").read_text()
    header = (REPO / "generated" / "nnvsic_model.h").read_text()
    assert "depth-first" in header and "depth-first" in guide
    assert "URDF's joint order" not in guide
    api = (REPO / "runtime" / "include" / "nnvsic.h").read_text()
    assert "sensor `arm` (0 or 1)" in api and "0 for arm 1's sensor, 1 for arm 2's" in guide
