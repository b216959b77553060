"""The package's layout: imports run one way, no circle, no folder holds the bulk, docstrings.

The layers, lowest first, are :data:`LAYERS` (docs/design.md, "The layout"). A module may
import from its own layer or a lower one, never from a higher one, and the module graph has
no circle (Tarjan's strongly connected components over every ``import`` in a file, function
bodies included). ``python -m tests.test_layout`` prints the measures of the closing notes:
circles, upward imports, the largest folder's share of the lines.
"""

from __future__ import annotations

import ast
import sys
from collections.abc import Iterable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "modelgen"

LAYERS: tuple[tuple[str, ...], ...] = (
    ("modelgen", "errors"),          # the root package (version) and the error types
    ("resources", "files"),          # where resources live; writing files whole
    ("param_ranges", "config"),      # the range table; the scene config and its schema
    ("robots",),                     # URDF -> Pinocchio arm models
    ("cycle_layout", "param_names"), # the cycle's vectors; one name per parameter
    ("contract",),                   # status codes, flags, StepResult, the controller protocol
    ("symbolic", "reference"),       # CasADi graph; the independent numpy/Pinocchio twin
    ("export",),                     # C code generation (templates/, generated/)
    ("binding", "runtime"),          # ctypes handle on the C library (runtime: re-export)
    ("sim",),                        # one closed loop: world, plants, trace, loop
    ("scene",),                      # authoring tools: IK, rest-pose, check
    ("experiments",),                # many cases and their verdicts
    ("cli", "docs"),                 # the command line; `make docs`
)
"""Units of the package (a top-level module or sub-package of modelgen), lowest layer first."""

MAX_FOLDER_SHARE = 0.25
"""No folder's own ``.py`` files hold more than this share of the package's Python lines."""


def _modules(root: Path = PACKAGE) -> dict[str, Path]:
    mods: dict[str, Path] = {}
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = path
    return mods


def _targets(mod: str, path: Path, mods: dict[str, Path]) -> Iterable[str]:
    """The modelgen modules that ``mod`` imports (anywhere in the file)."""
    package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name in mods:
                    yield a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                src = ".".join(base + ([node.module] if node.module else []))
            else:
                src = node.module or ""
            if not src.startswith("modelgen"):
                continue
            for a in node.names:
                sub = f"{src}.{a.name}"
                yield sub if sub in mods else src


def import_graph(root: Path = PACKAGE) -> dict[str, set[str]]:
    """Module -> the modelgen modules it imports (self-imports left out)."""
    mods = _modules(root)
    return {m: {t for t in _targets(m, p, mods) if t != m and t in mods} for m, p in mods.items()}


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    sys.setrecursionlimit(max(10_000, sys.getrecursionlimit()))

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def unit_of(mod: str) -> str:
    """The layer unit of a module: ``modelgen`` itself or its first component below it."""
    parts = mod.split(".")
    return "modelgen" if len(parts) == 1 else parts[1]


def rank(mod: str) -> int:
    """The layer of a module (index into :data:`LAYERS`); KeyError for a unit not placed."""
    unit = unit_of(mod)
    for k, names in enumerate(LAYERS):
        if unit in names:
            return k
    raise KeyError(unit)


def upward(graph: dict[str, set[str]]) -> list[tuple[str, str]]:
    """Every import from a lower layer to a higher one."""
    return sorted((a, b) for a, bs in graph.items() for b in bs if rank(b) > rank(a))


def folder_shares(root: Path = PACKAGE) -> dict[str, tuple[int, float]]:
    """Folder (relative to the repository) -> (lines of its own .py files, share of all)."""
    lines: dict[str, int] = {}
    for path in root.rglob("*.py"):
        folder = str(path.parent.relative_to(root.parent))
        lines[folder] = lines.get(folder, 0) + len(path.read_text().splitlines())
    total = sum(lines.values())
    return {f: (n, n / total) for f, n in sorted(lines.items())}


def test_every_unit_has_a_layer() -> None:
    units = {unit_of(m) for m in _modules()}
    placed = {u for names in LAYERS for u in names}
    assert units <= placed, f"place these in LAYERS: {sorted(units - placed)}"


def test_no_import_circle() -> None:
    assert circles(import_graph()) == []


def test_no_upward_import() -> None:
    assert upward(import_graph()) == []


def test_the_checks_see_a_circle_and_an_upward_import(tmp_path: Path) -> None:
    """The checks themselves: a planted circle and an upward import are found."""
    pkg = tmp_path / "modelgen"
    (pkg / "sim").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "errors.py").write_text("from modelgen.sim.loop import run\n")
    (pkg / "sim" / "__init__.py").write_text("")
    (pkg / "sim" / "loop.py").write_text("def run():\n    from modelgen.sim import trace\n")
    (pkg / "sim" / "trace.py").write_text("from modelgen.sim.loop import run\n")
    graph = import_graph(pkg)
    assert circles(graph) == [["modelgen.sim.loop", "modelgen.sim.trace"]]
    assert upward(graph) == [("modelgen.errors", "modelgen.sim.loop")]


def test_no_folder_holds_more_than_a_quarter() -> None:
    big = {f: round(s, 3) for f, (_, s) in folder_shares().items() if s > MAX_FOLDER_SHARE}
    assert big == {}


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")),
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_first_docstring_line_says_what_the_file_holds(path: Path) -> None:
    doc = ast.get_docstring(ast.parse(path.read_text()))
    assert doc, "no module docstring"
    first = doc.splitlines()[0].strip()
    assert len(first.split()) >= 4 and first.endswith((".", ":")) and "TODO" not in first, first


def main() -> int:
    """Print the layout's measures: circles, upward imports, each folder's share of lines."""
    graph = import_graph()
    print(f"modules: {len(graph)}, imports: {sum(len(v) for v in graph.values())}")
    print(f"circles: {circles(graph)}")
    print(f"upward imports: {upward(graph)}")
    for folder, (n, share) in folder_shares().items():
        print(f"  {folder:32s} {n:6d} lines  {100 * share:5.1f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
