"""``nnvsic export``: the C package, its CMake/make/pkg-config builds, prefixes and the ABI guard.

Exports are built with the system compiler, CMake and pkg-config (``make test`` installs them;
without them these tests skip). The consumers are compiled with ``-Werror``, so the headers
are clean for a user's build too.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from modelgen.cli import main
from modelgen.config import DATA_DIR, load_config
from modelgen.contract import COMMANDS, PHASE_NAMES, STATUS, STATUS_NAMES
from modelgen.export.generate import MANIFEST, STAMP_MARK, TEMPLATE_DIR
from modelgen.export.package import (
    package_files,
    rename_prefix,
    unprefixed_names,
)
from modelgen.reference.controller import ReferenceController
from tests.tolerances import FLOAT32_DQ_ABS, RUNTIME_TWIN_REL

REPO = Path(__file__).resolve().parents[1]
PANDA = DATA_DIR / "configs" / "panda.toml"
TOOLS = ("cc", "cmake", "pkg-config", "nm", "readelf", "make")
CONSUMER_WARNINGS = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion",
                     "-Wdouble-promotion", "-Werror"]
CYCLES = 20

needs_tools = pytest.mark.skipif(
    any(shutil.which(t) is None for t in TOOLS),
    reason=f"needs {', '.join(TOOLS)} (make test installs them)")


def run(cmd: Sequence[str | Path], **kw: object) -> str:
    """Run a command; fail the test with its output when it fails."""
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, check=False,
                          **kw)  # type: ignore[call-overload]
    if proc.returncode != 0:
        pytest.fail(f"{' '.join(map(str, cmd))} exited {proc.returncode}:\n"
                    f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return str(proc.stdout)


def export(out: Path, *args: str) -> Path:
    assert main(["export", "--out", str(out), *args]) == 0
    return out


# -- the program that steps an export -----------------------------------------------------------

STEPPER = r"""
static int nnvsic_stepper(int cycles)
{
    static nnvsic_ctx ctx;
    static nnvsic_params params;
    nnvsic_input in;
    nnvsic_output out;
    nnvsic_status st;
    int i, k;
    params = nnvsic_default_params;
    st = nnvsic_init(&ctx, &params, NNVSIC_METHOD_NNVSIC);
    printf("nnvsic init %d %s %d\n", (int)st, NNVSIC_MODEL_NAME, (int)sizeof(nnvsic_real));
    if (nnvsic_command(&ctx, NNVSIC_CMD_GRASP) != NNVSIC_OK) { /* tare at rest, approach */
        return -1;
    }
    for (k = 0; k < cycles; ++k) {
        for (i = 0; i < NNVSIC_NQ1; ++i) {
            in.q1[i] = params.cycle[NNVSIC_PARAM_ARM1_Q_REST + i];
        }
        for (i = 0; i < NNVSIC_NQ2; ++i) {
            in.q2[i] = params.cycle[NNVSIC_PARAM_ARM2_Q_REST + i];
        }
        for (i = 0; i < 6; ++i) {
            in.w1[i] = i == 2 ? NNVSIC_R(30.0) : NNVSIC_R(0.0);
            in.w2[i] = in.w1[i];
            in.xod[i] = params.x_o0[i];
            in.dxod[i] = 0;
            in.ddxod[i] = 0;
        }
        in.seq1 = in.seq2 = (uint32_t)(k + 1);
        st = nnvsic_step(&ctx, &in, &out);
        printf("nnvsic %d %d", k, (int)st);
        for (i = 0; i < NNVSIC_NQ1; ++i) {
            printf(" %.17g", (double)out.q_cmd1[i]);
        }
        for (i = 0; i < NNVSIC_NQ2; ++i) {
            printf(" %.17g", (double)out.q_cmd2[i]);
        }
        printf("\n");
    }
    return (int)st;
}
"""
"""Steps a model ``cycles`` times at its rest posture with a 30 N squeeze along each sensor z,
after NNVSIC_CMD_GRASP (the tare, which the 30 N refuse, then the approach), printing
``PREFIX k status q_cmd1... q_cmd2...``; instantiated per prefix by rename_prefix."""


def stepper_program(prefixes: Sequence[str]) -> str:
    """A C program that includes and steps every export of ``prefixes``, one after the other."""
    head = "#include <stdint.h>\n#include <stdio.h>\n\n"
    head += "".join(f'#include "{p}.h"\n' for p in prefixes)
    body = "".join(rename_prefix(STEPPER, p) for p in prefixes)
    calls = "".join(f"    {p}_stepper({CYCLES});\n" for p in prefixes)
    return f"{head}{body}\nint main(void)\n{{\n{calls}    return 0;\n}}\n"


@dataclass
class Run:
    """What the stepper printed for one export."""

    init: int
    scene: str
    real_size: int
    status: list[int]
    q_cmd: np.ndarray


def parse_runs(text: str) -> dict[str, Run]:
    runs: dict[str, Run] = {}
    for line in text.splitlines():
        words = line.split()
        if words[1] == "init":
            runs[words[0]] = Run(int(words[2]), words[3], int(words[4]), [], np.zeros((0, 0)))
        else:
            r = runs[words[0]]
            r.status.append(int(words[2]))
            row = np.array([float(x) for x in words[3:]])[None, :]
            r.q_cmd = row if r.q_cmd.size == 0 else np.vstack([r.q_cmd, row])
    return runs


def reference_run(config: Path | None) -> tuple[list[int], np.ndarray]:
    """The Python reference on the stepper's inputs: statuses and [q_cmd1, q_cmd2] per cycle."""
    ref = ReferenceController.from_config(config, method="nnvsic")
    lay = ref.layout
    q1 = ref.params[lay.params.slice("arm1_q_rest")]
    q2 = ref.params[lay.params.slice("arm2_q_rest")]
    w = np.array([0.0, 0.0, 30.0, 0.0, 0.0, 0.0])
    status, rows = [], []
    assert ref.command("grasp") == 0
    for k in range(CYCLES):
        r = ref.step(q1, q2, w, w, ref.runtime.x_o0, np.zeros(6), np.zeros(6),
                     seq1=k + 1, seq2=k + 1)
        status.append(r.status)
        rows.append(np.concatenate([r.q_cmd1, r.q_cmd2]))
    return status, np.array(rows)


def check_against_reference(run_: Run, config: Path | None, abs_tol: float | None) -> None:
    """Statuses equal; commands within RUNTIME_TWIN_REL (double) or ``abs_tol`` (float32)."""
    status, q_ref = reference_run(config)
    assert run_.init == 0
    assert run_.status == status
    if abs_tol is None:
        assert np.max(np.abs(run_.q_cmd - q_ref) / (1.0 + np.abs(q_ref))) <= RUNTIME_TWIN_REL
    else:
        assert np.max(np.abs(run_.q_cmd - q_ref)) <= abs_tol
    assert np.max(np.abs(np.diff(q_ref, axis=0))) > 1e-6  # the commands move: not a no-op


# -- fixtures: exports built with CMake and installed -------------------------------------------

@dataclass
class Installed:
    """An export built and installed with CMake."""

    prefix: str
    package: Path
    build: Path
    root: Path


def cmake_install(package: Path, work: Path, prefix: str) -> Installed:
    build, root = work / f"{prefix}-build", work / f"{prefix}-root"
    run(["cmake", "-S", package, "-B", build, f"-D{prefix.upper()}_WERROR=ON",
         f"-D{prefix.upper()}_BUILD_EXAMPLE=ON"])
    run(["cmake", "--build", build, "-j", "1"])
    run(["cmake", "--install", build, "--prefix", root])
    return Installed(prefix, package, build, root)


@pytest.fixture(scope="module")
def two(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Installed]:
    """The default scene as ``arm9`` (double) and the Panda scene as ``panda`` (float32)."""
    if any(shutil.which(t) is None for t in TOOLS):
        pytest.skip(f"needs {', '.join(TOOLS)} (make test installs them)")
    work = tmp_path_factory.mktemp("exports")
    arm9 = export(work / "arm9-pkg", "--prefix", "arm9")
    panda = export(work / "panda-pkg", "--config", str(PANDA), "--prefix", "panda",
                   "--precision", "float32")
    return {"arm9": cmake_install(arm9, work, "arm9"),
            "panda": cmake_install(panda, work, "panda")}


@needs_tools
def test_two_exports_link_into_one_program_and_each_runs_its_scene(
        two: dict[str, Installed], tmp_path: Path) -> None:
    """find_package of both, one program: each steps its own scene, as the reference does."""
    (tmp_path / "two_models.c").write_text(stepper_program(["arm9", "panda"]))
    (tmp_path / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.13)\nproject(two_models C)\n"
        "find_package(arm9 0.1 CONFIG REQUIRED)\nfind_package(panda CONFIG REQUIRED)\n"
        "add_executable(two_models two_models.c)\n"
        f"target_compile_options(two_models PRIVATE {' '.join(CONSUMER_WARNINGS)})\n"
        "target_link_libraries(two_models PRIVATE arm9::arm9 panda::panda)\n")
    prefix_path = ";".join(str(i.root) for i in two.values())
    run(["cmake", "-S", tmp_path, "-B", tmp_path / "b", f"-DCMAKE_PREFIX_PATH={prefix_path}"])
    run(["cmake", "--build", tmp_path / "b"])
    runs = parse_runs(run([tmp_path / "b" / "two_models"]))
    assert (runs["arm9"].scene, runs["arm9"].real_size) == ("default", 8)
    assert (runs["panda"].scene, runs["panda"].real_size) == ("panda", 4)
    assert runs["arm9"].q_cmd.shape[1] == 18 and runs["panda"].q_cmd.shape[1] == 14
    check_against_reference(runs["arm9"], None, None)
    check_against_reference(runs["panda"], PANDA, FLOAT32_DQ_ABS)
    # the two-model example of docs/firmware.md, with its prefixes left/right as arm9/panda
    doc = (REPO / "docs" / "firmware.md").read_text()
    section = doc[doc.index("## 6."):doc.index("## 7.")]
    snippet = re.findall(r"```c\n(.*?)```", section, re.S)[0]
    for a, b in (("left", "arm9"), ("right", "panda"), ("LEFT", "ARM9"), ("RIGHT", "PANDA")):
        snippet = snippet.replace(a, b)
    (tmp_path / "doc.c").write_text(snippet + "\n#include <stdio.h>\nint main(void)\n{\n"
                                    '    printf("%d\\n", start_both());\n    return 0;\n}\n')
    includes = [f"-I{i.root / 'include'}" for i in two.values()]
    libs = [str(i.root / "lib" / f"lib{i.prefix}.a") for i in two.values()]
    run(["cc", *CONSUMER_WARNINGS, *includes, tmp_path / "doc.c", *libs, "-lm", "-o",
         tmp_path / "doc"])
    assert run([tmp_path / "doc"]).strip() == "1"
    if shutil.which("c++"):  # the headers are valid C++ too
        flags = [f"-I{i.root / 'include'}" for i in two.values()]
        run(["c++", "-x", "c++", "-std=c++11", "-Wall", "-Wextra", "-Werror", "-fsyntax-only",
             *flags, tmp_path / "two_models.c"])


@needs_tools
def test_pkg_config_consumer_links_both(two: dict[str, Installed], tmp_path: Path) -> None:
    """``cc $(pkg-config --cflags --libs arm9 panda)``: shared and static links both run."""
    src = tmp_path / "two_models.c"
    src.write_text(stepper_program(["arm9", "panda"]))
    env = dict(os.environ, PKG_CONFIG_PATH=os.pathsep.join(
        str(i.root / "lib" / "pkgconfig") for i in two.values()))
    outputs: list[str] = []
    # PREFIX-shared.pc: the shared library (found at run time by the rpath here); PREFIX.pc,
    # with or without --static: the archives, exactly as docs/firmware.md shows them, with no
    # flag of ours added
    for extra, names in (([], ["arm9-shared", "panda-shared"]), ([], ["arm9", "panda"]),
                         (["--static"], ["arm9", "panda"])):
        flags = run(["pkg-config", "--cflags", "--libs", *extra, *names], env=env).split()
        exe = tmp_path / f"app{len(outputs)}"
        rpath = [] if outputs else [f"-Wl,-rpath,{i.root / 'lib'}" for i in two.values()]
        run(["cc", *CONSUMER_WARNINGS, src, *flags, *rpath, "-o", exe])
        outputs.append(run([exe], env={k: v for k, v in os.environ.items()
                                       if k != "LD_LIBRARY_PATH"}))
    assert "libarm9.so.0" in run(["readelf", "-d", tmp_path / "app0"])
    for static in ("app1", "app2"):
        assert "libarm9.so" not in run(["readelf", "-d", tmp_path / static])
    assert outputs[0] == outputs[2]
    assert outputs[0] == outputs[1]
    runs = parse_runs(outputs[0])
    check_against_reference(runs["arm9"], None, None)


@needs_tools
def test_install_tree_soname_and_package_files(two: dict[str, Installed]) -> None:
    for inst in two.values():
        p, lib = inst.prefix, inst.root / "lib"
        for name in (f"lib{p}.a", f"lib{p}.so", f"lib{p}.so.0", f"lib{p}.so.0.1.0",
                     f"cmake/{p}/{p}-config.cmake", f"cmake/{p}/{p}-config-version.cmake",
                     f"pkgconfig/{p}.pc"):
            assert (lib / name).exists(), name
        assert (lib / f"lib{p}.so").resolve() == (lib / f"lib{p}.so.0.1.0").resolve()
        assert f"Library soname: [lib{p}.so.0]" in run(["readelf", "-d", lib / f"lib{p}.so"])
        assert (inst.root / "include" / f"{p}.h").is_file()
        assert (inst.root / "include" / f"{p}_config.h").is_file()
        assert (inst.build / f"{p}_example").is_file()  # the example main compiles and links
    config_h = (two["panda"].root / "include" / "panda_config.h").read_text()
    assert "#define PANDA_FLOAT32 1" in config_h
    assert "#define panda_casadi_real float" in config_h
    assert "ARM9_FLOAT32 1" not in (two["arm9"].root / "include" / "arm9_config.h").read_text()


@needs_tools
def test_every_symbol_and_name_carries_the_prefix(two: dict[str, Installed]) -> None:
    """Every global of the archives, and every name the headers declare, has the prefix.

    nm lists the archives' globals; the headers hold no nnvsic or casadi name outside their
    stamps.
    """
    for inst in two.values():
        p = inst.prefix
        out = run(["nm", "-g", "--defined-only", inst.root / "lib" / f"lib{p}.a"])
        symbols = [w[2] for w in (ln.split() for ln in out.splitlines()) if len(w) == 3]
        assert len(symbols) > 50
        assert [s for s in symbols if not s.startswith(f"{p}_")] == []
        dyn = run(["nm", "-D", "--defined-only", inst.root / "lib" / f"lib{p}.so"])
        dsyms = [w[2] for w in (ln.split() for ln in dyn.splitlines()) if len(w) == 3]
        assert dsyms and [s for s in dsyms if not s.startswith(f"{p}_")] == []
        for header in sorted((inst.root / "include").glob("*.h")):
            text = header.read_text()
            assert header.name.startswith(p), header
            assert unprefixed_names(text, p) == [], header
            body = text.split(" */\n", 1)[1]
            assert re.findall(r"\b(?:nnvsic|NNVSIC|casadi|CASADI)_\w*", body) == [], header


def test_unprefixed_names_finds_each_kind_of_declaration() -> None:
    header = """
/* comment: nnvsic_x, "string" */
#ifndef P_H
#define P_H
#define BAD_MACRO 1
#define p_good(x) (x)
#ifdef __cplusplus
extern "C" {
#endif
typedef double p_real;
typedef struct { p_real field_ok; int other; } bad_struct;
typedef enum { P_OK = 0, BAD_ENUM = -1 } p_status;
typedef int (*bad_fn_ptr)(const p_real *arg);
extern const p_real bad_variable;
p_status bad_function(p_real *x, int n);
p_status (p_paren)(int method);
p_status (bad_paren)(int method);
typedef char p_check[sizeof(p_real) == 8 ? 1 : -1];
#ifdef __cplusplus
}
#endif
#endif
"""
    assert unprefixed_names(header, "p") == sorted(
        ["BAD_MACRO", "bad_struct", "BAD_ENUM", "bad_fn_ptr", "bad_variable", "bad_function",
         "bad_paren"])
    clean = "\n".join(ln for ln in header.splitlines() if "bad" not in ln.lower())
    assert unprefixed_names(clean, "p") == []


def test_rename_prefix_works_on_tokens() -> None:
    text = ('#include "nnvsic_model.h"\nNNVSIC_OK nnvsic_step(casadi_real* x); '
            'CASADI_PREFIX(f0) "NNVSIC_E_ARG" mynnvsic_x nnvsicx')
    assert rename_prefix(text, "abc") == (
        '#include "abc_model.h"\nABC_OK abc_step(abc_casadi_real* x); '
        'ABC_CASADI_PREFIX(f0) "ABC_E_ARG" mynnvsic_x nnvsicx')


def test_status_table_of_python_equals_the_c_enum() -> None:
    text = (REPO / "runtime" / "include" / "nnvsic_types.h").read_text()

    def enum_of(name: str) -> dict[int, str]:
        body = text[:text.index(f"}} {name};")].rsplit("typedef enum {", 1)[1]
        return {int(v): n for n, v in re.findall(r"^\s*(NNVSIC_[A-Z_0-9]+) = (-?\d+)", body,
                                                 re.M)}

    assert enum_of("nnvsic_status") == STATUS_NAMES
    assert enum_of("nnvsic_phase_id") == PHASE_NAMES
    assert enum_of("nnvsic_command_id") == {v: f"NNVSIC_CMD_{k.upper()}"
                                            for k, v in COMMANDS.items()}
    assert STATUS["NNVSIC_E_ABI"] == -10


def test_every_package_template_is_used() -> None:
    files = package_files(load_config(), prefix="q")
    used = {f.made_by.removeprefix("template templates/package/") for f in files
            if f.made_by.startswith("template templates/package/")}
    assert used == {p.name for p in (TEMPLATE_DIR / "package").glob("*.j2")}


def test_stamps_name_the_export_command(tmp_path: Path) -> None:
    export(tmp_path / "x", "--config", str(PANDA), "--prefix", "pa", "--methods",
           "nnvsic,cic", "--precision", "float32")
    command = ("nnvsic export --config panda.toml --out <this folder> --prefix pa "
               "--methods cic,nnvsic --precision float32")
    files = [p for p in (tmp_path / "x").rglob("*") if p.is_file() and p.name != MANIFEST]
    assert len(files) >= 17
    for path in files:
        head = "\n".join(path.read_text().splitlines()[:3])
        assert STAMP_MARK in head and f"regenerate with `{command}`" in head, path
    default = package_files(load_config())
    assert all("regenerate with `nnvsic export --out <this folder>`." in f.text[:200]
               for f in default)


def test_export_rewrites_its_own_files_and_keeps_the_users(tmp_path: Path) -> None:
    out = export(tmp_path / "pkg", "--prefix", "aa")
    (out / "build").mkdir()
    (out / "build" / "keep.txt").write_text("user's")
    (out / "notes.md").write_text("user's")
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*.c")}
    export(out, "--prefix", "aa")
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*.c")} == before  # unchanged: untouched
    export(out, "--prefix", "bb")  # another prefix: the old package's files go
    assert not list(out.rglob("aa*")) and (out / "include" / "bb.h").is_file()
    assert (out / "build" / "keep.txt").read_text() == "user's"
    assert (out / "notes.md").read_text() == "user's"


@pytest.mark.parametrize("args, message", [
    (["--prefix", "Bad"], "lower-case C identifier"),
    (["--prefix", "a__b"], "lower-case C identifier"),
    (["--prefix", "m"], "clashes"),
    (["--prefix", "int"], "clashes"),
    (["--methods", "nnvsic,pid"], "unknown method pid"),
    (["--methods", ","], "expected a comma-separated list"),
    (["--config", "no/such.toml"], "no/such.toml"),
])
def test_bad_arguments_are_one_line_errors(args: list[str], message: str, tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "pkg"
    assert main(["export", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nnvsic: error: ") and err.count("\n") == 1 and message in err
    assert not out.exists()


def test_a_foreign_file_in_the_way_is_an_error_and_nothing_is_written(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "pkg"
    (out / "include").mkdir(parents=True)
    (out / "include" / "nnvsic.h").write_text("/* mine */\n")
    assert main(["export", "--out", str(out)]) == 2
    assert "was not written by nnvsic" in capsys.readouterr().err
    assert sorted(p.name for p in out.rglob("*")) == ["include", "nnvsic.h"]
    (tmp_path / "file").write_text("")
    assert main(["export", "--out", str(tmp_path / "file")]) == 2


# -- the plain Makefile, one-method builds and the ABI guard (same prefix, other builds) -------

@pytest.fixture(scope="module")
def nnvsic_builds(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Exports with the default prefix, built at -O0 by their plain Makefile.

    The default scene in double and in float32, the Panda scene in double, and the default
    scene with the NNVSIC cycle only; each installed (static and shared) into its own root.
    """
    if any(shutil.which(t) is None for t in TOOLS):
        pytest.skip(f"needs {', '.join(TOOLS)} (make test installs them)")
    work = tmp_path_factory.mktemp("abi")
    variants = {"double": [], "float32": ["--precision", "float32"],
                "panda": ["--config", str(PANDA)], "one": ["--methods", "nnvsic"]}
    out = {}
    for name, args in variants.items():
        pkg = export(work / name, *args)
        run(["make", "-s", "-C", pkg, "CFLAGS=-O0", "WERROR=-Werror", "install",
             f"PREFIX={work / (name + '-root')}"])
        out[name] = work / (name + "-root")
    return out


ABI_PROGRAM = r"""
#include <stdio.h>
#include <string.h>
#include "nnvsic.h"

/* The output with 4 kB of guard after it: a library of another layout must write neither. */
static struct {
    nnvsic_output out;
    unsigned char guard[4096];
} box, pattern;

int main(void)
{
    static nnvsic_ctx ctx;
    static nnvsic_params params;
    static nnvsic_input in;
    nnvsic_status st;
    memset(&ctx, 0, sizeof ctx);
    ctx.initialised = 1; /* a context that was in use: init must clear it even when it fails */
    memset(&box, 0x5a, sizeof box);
    memcpy(&pattern, &box, sizeof box);
    params = nnvsic_default_params;
    st = nnvsic_init(&ctx, &params, NNVSIC_METHOD_NNVSIC);
    printf("init %d %s\n", (int)st, nnvsic_status_name((int)st));
    st = nnvsic_step(&ctx, &in, &box.out);
    printf("step %d %s\n", (int)st, memcmp(&box, &pattern, sizeof box) == 0 ? "untouched"
                                                                             : "written");
    return 0;
}
"""


def build_abi_program(headers_of: Path, tmp: Path, name: str) -> Path:
    """ABI_PROGRAM compiled against ``headers_of``'s headers, linked with its shared library."""
    (tmp / "abi.c").write_text(ABI_PROGRAM)
    exe = tmp / name
    run(["cc", *CONSUMER_WARNINGS, f"-I{headers_of / 'include'}", tmp / "abi.c",
         f"-L{headers_of / 'lib'}", "-lnnvsic", "-lm", "-o", exe])
    return exe


def run_with_library(exe: Path, lib_root: Path) -> list[str]:
    """Run ``exe`` with the shared library of ``lib_root`` (same SONAME, another build)."""
    env = dict(os.environ, LD_LIBRARY_PATH=str(lib_root / "lib"))
    return run([exe], env=env).splitlines()


@needs_tools
def test_abi_guard_rejects_a_library_of_another_precision(
        nnvsic_builds: dict[str, Path], tmp_path: Path) -> None:
    exe = build_abi_program(nnvsic_builds["double"], tmp_path, "against_double")
    control = run_with_library(exe, nnvsic_builds["double"])
    assert control[0] == "init 0 NNVSIC_OK" and control[1].endswith(" written")
    assert not control[1].startswith("step -9")
    lines = run_with_library(exe, nnvsic_builds["float32"])
    assert lines == ["init -10 NNVSIC_E_ABI", "step -9 untouched"]
    # and the other way round, linked statically against the other archive
    (tmp_path / "abi.c").write_text(ABI_PROGRAM)
    f32 = nnvsic_builds["float32"]
    run(["cc", *CONSUMER_WARNINGS, f"-I{f32 / 'include'}", "-c", tmp_path / "abi.c", "-o",
         tmp_path / "abi32.o"])
    run(["cc", tmp_path / "abi32.o", nnvsic_builds["double"] / "lib" / "libnnvsic.a", "-lm",
         "-o", tmp_path / "static_mix"])
    assert run([tmp_path / "static_mix"]).splitlines() == ["init -10 NNVSIC_E_ABI",
                                                           "step -9 untouched"]


@needs_tools
def test_abi_guard_rejects_a_library_of_another_scene(
        nnvsic_builds: dict[str, Path], tmp_path: Path) -> None:
    exe = build_abi_program(nnvsic_builds["double"], tmp_path, "against_default")
    assert run_with_library(exe, nnvsic_builds["panda"]) == ["init -10 NNVSIC_E_ABI",
                                                             "step -9 untouched"]


@needs_tools
def test_abi_check_compares_each_field(nnvsic_builds: dict[str, Path], tmp_path: Path) -> None:
    """nnvsic_init_abi with one field wrong at a time; the right ones pass."""
    root = nnvsic_builds["double"]
    (tmp_path / "fields.c").write_text(r"""
#include <stdio.h>
#include "nnvsic.h"
static nnvsic_ctx ctx;
static nnvsic_params params;
static int try_init(const char *digest, int32_t real, int32_t c, int32_t p)
{
    return (int)nnvsic_init_abi(&ctx, &params, NNVSIC_METHOD_CIC, digest, real, c, p);
}
int main(void)
{
    const int32_t r = (int32_t)sizeof(nnvsic_real), c = (int32_t)sizeof(nnvsic_ctx);
    const int32_t p = (int32_t)sizeof(nnvsic_params);
    params = nnvsic_default_params;
    printf("%d %d %d %d %d %d\n", try_init(NNVSIC_MODEL_DIGEST, r, c, p),
           try_init("0123", r, c, p), try_init(NNVSIC_MODEL_DIGEST, 4, c, p),
           try_init(NNVSIC_MODEL_DIGEST, r, c - 8, p), try_init(NNVSIC_MODEL_DIGEST, r, c, p + 8),
           try_init(NULL, r, c, p));
    return 0;
}
""")
    run(["cc", *CONSUMER_WARNINGS, f"-I{root / 'include'}", tmp_path / "fields.c",
         root / "lib" / "libnnvsic.a", "-lm", "-o", tmp_path / "fields"])
    assert run([tmp_path / "fields"]).split() == ["0", "-10", "-10", "-10", "-10", "-1"]


@needs_tools
def test_one_method_export_holds_only_that_cycle(nnvsic_builds: dict[str, Path],
                                                 tmp_path: Path) -> None:
    root = nnvsic_builds["one"]
    out = run(["nm", "-g", "--defined-only", root / "lib" / "libnnvsic.a"])
    assert "nnvsic_law_nnvsic" in out
    for other in ("cic", "vdic", "vsic"):
        assert f"nnvsic_law_{other}\n" not in out
    (tmp_path / "one.c").write_text(r"""
#include <stdio.h>
#include "nnvsic.h"
int main(void)
{
    static nnvsic_ctx ctx;
    static nnvsic_params params;
    params = nnvsic_default_params;
    printf("%d %d %s\n", (int)nnvsic_init(&ctx, &params, NNVSIC_METHOD_CIC),
           (int)nnvsic_init(&ctx, &params, NNVSIC_METHOD_NNVSIC), NNVSIC_EXPORTED_METHODS);
    return 0;
}
""")
    run(["cc", *CONSUMER_WARNINGS, f"-I{root / 'include'}", tmp_path / "one.c",
         root / "lib" / "libnnvsic.a", "-lm", "-o", tmp_path / "one"])
    assert run([tmp_path / "one"]).split() == [str(STATUS["NNVSIC_E_METHOD"]), "0", "nnvsic"]


@needs_tools
def test_plain_makefile_installs_a_pkg_config_tree(nnvsic_builds: dict[str, Path],
                                                   tmp_path: Path) -> None:
    """``make install`` of the package, then a pkg-config consumer that matches the reference.

    With the default prefix the API is that of runtime/include/nnvsic.h.
    """
    root = nnvsic_builds["double"]
    env = dict(os.environ, PKG_CONFIG_PATH=str(root / "lib" / "pkgconfig"))
    flags = run(["pkg-config", "--cflags", "--libs", "nnvsic"], env=env).split()
    (tmp_path / "step.c").write_text(stepper_program(["nnvsic"]))
    run(["cc", *CONSUMER_WARNINGS, tmp_path / "step.c", *flags, f"-Wl,-rpath,{root / 'lib'}",
         "-o", tmp_path / "step"])
    runs = parse_runs(run([tmp_path / "step"]))
    check_against_reference(runs["nnvsic"], None, None)
    assert "Library soname: [libnnvsic.so.0]" in run(
        ["readelf", "-d", root / "lib" / "libnnvsic.so"])
    api = rename_prefix((REPO / "runtime" / "include" / "nnvsic.h").read_text(), "nnvsic")
    installed = (root / "include" / "nnvsic.h").read_text()
    assert installed.split(" */\n", 1)[1].replace('#include "nnvsic_config.h"\n', "", 1) == api


def test_generate_stamps_name_their_command(tmp_path: Path) -> None:
    """`make generate` only for the repository's generated/; else the command line itself."""
    for args, command in (([], "nnvsic generate --out <this folder>"),
                          (["--config", str(PANDA)],
                           "nnvsic generate --config panda.toml --out <this folder>")):
        out = tmp_path / str(len(args))
        assert main(["generate", *args, "--out", str(out)]) == 0
        for path in out.iterdir():
            if path.name != MANIFEST:  # the list of what the run wrote (JSON)
                assert f"regenerate with `{command}`." in path.read_text()[:200], path
    committed = (REPO / "generated" / "nnvsic_model.h").read_text()[:200]
    assert "regenerate with `make generate`." in committed


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
def test_one_precision_flag_alone_fails_at_compile_time(tmp_path: Path) -> None:
    """In a hand-made build of the checkout, -DNNVSIC_FLOAT32 without -Dcasadi_real=float."""
    (tmp_path / "a.c").write_text('#include "nnvsic.h"\nint main(void) { return 0; }\n')
    base = ["cc", "-std=c99", "-fsyntax-only", f"-I{REPO / 'runtime' / 'include'}",
            f"-I{REPO / 'generated'}", str(tmp_path / "a.c")]
    for flags, ok in (([], True), (["-DNNVSIC_FLOAT32", "-Dcasadi_real=float"], True),
                      (["-DNNVSIC_FLOAT32"], False), (["-Dcasadi_real=float"], False)):
        proc = subprocess.run(base + flags, capture_output=True, text=True, check=False)
        assert (proc.returncode == 0) == ok, (flags, proc.stderr)
        assert ok or "nnvsic_real_is_casadi_real" in proc.stderr


def test_a_reexport_keeps_the_users_copies_and_edits(tmp_path: Path) -> None:
    """Only what the last export wrote, unchanged, is removed.

    Never a copy that carries the stamp text (a firmware started from the example, tuned
    params), never an edited file.
    """
    out = export(tmp_path / "pkg", "--prefix", "aa")
    mine = out / "examples" / "my_firmware.c"
    mine.write_text((out / "examples" / "example_main.c").read_text())
    tuned = out / "src" / "aa_params_tuned.c"
    tuned.write_text((out / "src" / "aa_params.c").read_text())
    edited = out / "src" / "aa_kin.c"
    edited.write_text(edited.read_text() + "/* my fix */\n")
    export(out, "--prefix", "bb")
    assert mine.is_file() and tuned.is_file() and edited.read_text().endswith("/* my fix */\n")
    assert not (out / "include" / "aa.h").exists() and (out / "include" / "bb.h").is_file()
    export(out, "--prefix", "bb")  # a run that removes nothing keeps them too
    assert mine.is_file() and tuned.is_file() and edited.is_file()


def test_generate_keeps_the_users_copies(tmp_path: Path) -> None:
    gen = tmp_path / "gen"
    assert main(["generate", "--out", str(gen)]) == 0
    copy = gen / "my_main.c"
    copy.write_text((gen / "example_main.c").read_text())
    assert main(["generate", "--out", str(gen), "--methods", "nnvsic"]) == 0
    assert main(["generate", "--out", str(gen)]) == 0
    assert copy.is_file()


def test_generate_and_export_do_not_write_into_each_others_trees(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = export(tmp_path / "pkg")
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert main(["generate", "--out", str(out)]) == 2
    assert "holds an `nnvsic export` tree" in capsys.readouterr().err
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    (out / ".nnvsic-manifest.json").unlink()  # an export from before manifests: its markers
    assert main(["generate", "--out", str(out)]) == 2
    gen = tmp_path / "gen"
    assert main(["generate", "--out", str(gen)]) == 0
    assert main(["export", "--out", str(gen)]) == 2
    assert "holds an `nnvsic generate` tree" in capsys.readouterr().err
    assert sorted(p.name for p in gen.iterdir() if not p.name.startswith(".")) == sorted(
        p.name for p in (tmp_path / "gen").iterdir() if not p.name.startswith("."))


@pytest.mark.parametrize("prefix, other, name", [
    ("left_ft", "left", "left_ft_step"),      # the front-end of an export `left`
    ("left_kin", "left", "left_kin_tool_pose"),
    ("right_tare", "right", "right_tare"),    # nnvsic_tare
    ("a_casadi", "a", "a_casadi_real"),
])
def test_a_prefix_that_another_exports_names_would_hold_is_refused(
        prefix: str, other: str, name: str, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "pkg"
    assert main(["export", "--out", str(out), "--prefix", prefix]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"collides with an export of prefix '{other}'" in err
    assert not out.exists()
    # and the names really coincide: the other export defines what ours would
    mine = {n for f in package_files(load_config(), other) for n in re.findall(r"\w+", f.text)}
    assert name in mine


def test_prefixes_that_share_a_start_but_cannot_collide_are_accepted() -> None:
    for prefix in ("left_arm", "arm9", "robot_a", "left2"):
        assert package_files(load_config(), prefix)


@pytest.mark.parametrize("flags", [[], ["-DNNVSIC_FLOAT32"]])
def test_nnvsic_r_takes_any_constant_expression(tmp_path: Path, flags: list[str]) -> None:
    """NNVSIC_R(DT) and NNVSIC_R(1.0 / 3.0) compile in both precisions.

    In a static initialiser too (it pasted an f onto its argument: NNVSIC_R(DT) became DTf).
    """
    from modelgen.resources import resource

    src = tmp_path / "r.c"
    src.write_text('#include "nnvsic_types.h"\n#define DT 0.005\n'
                   "static const nnvsic_real dt = NNVSIC_R(DT);\n"
                   "static const nnvsic_real third = NNVSIC_R(1.0 / 3.0);\n"
                   "int main(void) { return !(dt > NNVSIC_R(0.0049) && dt < NNVSIC_R(0.0051)\n"
                   "    && third * NNVSIC_R(3.0) > NNVSIC_R(0.999)\n"
                   "    && sizeof dt == sizeof(nnvsic_real)); }\n")
    exe = tmp_path / "r"
    run(["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", *flags,
         "-I", resource("runtime", "include"), src, "-o", exe])
    run([exe])
