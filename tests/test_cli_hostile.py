"""The command line's promise under hostile input (issue 9, item 5).

Every user mistake gives exit status 2 and exactly one line on stderr, and writes nothing;
writes are whole or absent; a second run into a folder being written is refused; SIGINT
stops a campaign within 2 s and leaves clearly incomplete results. The table below runs
each bad command line in this process (file descriptor 2 captured, so a C library's own
prints would count).
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from modelgen.cli import main
from modelgen.config import DEFAULT_CONFIG
from modelgen.files import LOCK_NAME, OutputLock
from modelgen.resources import default_library

NNVSIC = [sys.executable, "-m", "modelgen.cli"]
DEFAULT_LIBRARY = default_library()
needs_lib = pytest.mark.skipif(DEFAULT_LIBRARY is None or not DEFAULT_LIBRARY.exists(),
                               reason="needs make build")

SIM = ["simulate", "--object", "plastic", "--trajectory", "circle", "--method", "cic",
       "--backend", "python", "--duration", "0.05", "--no-plots"]
SIM_OUT = [*SIM, "--out", "{tmp}/out"]
CAMPAIGN = ["campaign", "--duration", "0.05", "--jobs", "1", "--quiet", "--objects", "plastic",
            "--methods", "cic", "--trajectories", "circle", "--no-variants"]
SWEEP = ["sweep", "--duration", "0.05", "--jobs", "1", "--quiet", "--methods", "cic",
         "--stiffness", "500:5000:2", "--width-error", "0:0.01:2"]
REST = ["rest-pose", "--config", str(DEFAULT_CONFIG), "--no-path"]

BAD: dict[str, tuple[list[str], str]] = {
    # argv ({tmp}: the test's folder; {file}: a plain file in it), a part of the one line
    "no command": ([], "required: command"),
    "unknown command": (["bogus"], "invalid choice: 'bogus'"),
    "generate: --out a file": (["generate", "--out", "{file}"], "is a file, not a folder"),
    "generate: --out below a file": (["generate", "--out", "{file}/x"], "lies below the file"),
    "generate: --out holds a folder named like an output": (
        ["generate", "--out", "{tmp}/holds_h"], "holds a folder nnvsic_model.h"),
    "generate: missing config": (["generate", "--config", "{tmp}/none.toml", "--out",
                                  "{tmp}/out"], "config file not found"),
    "generate: malformed config": (["generate", "--config", "{tmp}/bad.toml", "--out",
                                    "{tmp}/out"], "malformed TOML"),
    "generate: unknown method": (["generate", "--methods", "bogus", "--out", "{tmp}/out"],
                                 "unknown method bogus"),
    "generate: empty methods": (["generate", "--methods", ",", "--out", "{tmp}/out"],
                                "--methods: expected"),
    "generate: unknown flag": (["generate", "--bogus"], "unrecognized arguments: --bogus"),
    "export: --out a file": (["export", "--out", "{file}"], "is a file, not a folder"),
    "export: --out below a file": (["export", "--out", "{file}/x"], "lies below the file"),
    "export: bad prefix": (["export", "--out", "{tmp}/out", "--prefix", "Bad-Prefix"],
                           "is not a lower-case C identifier"),
    "export: prefix with a newline": (["export", "--out", "{tmp}/out", "--prefix", "a\nb"],
                                      "is not a lower-case C identifier"),
    "export: prefix starting with a digit": (["export", "--out", "{tmp}/out", "--prefix",
                                              "9lives"], "is not a lower-case C identifier"),
    "export: reserved prefix": (["export", "--out", "{tmp}/out", "--prefix", "casadi"],
                                "clashes"),
    "export: bad precision": (["export", "--out", "{tmp}/out", "--precision", "half"],
                              "invalid choice: 'half'"),
    "export: no --out": (["export"], "required: --out"),
    "poses: --lib a text file": (["poses", "--lib", "{file}"], "is not a libnnvsic.so"),
    "poses: --lib missing": (["poses", "--lib", "{tmp}/none.so"], "no such file"),
    "poses: --lib another library": (["poses", "--lib", "{libm}"], "is not a libnnvsic.so"),
    "bench: --rounds 0": (["bench", "--rounds", "0"], "must be from 1 to 1000, got 0"),
    "bench: --rounds -1": (["bench", "--rounds", "-1"], "must be from 1 to 1000"),
    "bench: --rounds 1e300": (["bench", "--rounds", "1e300"], "expected a whole number"),
    "bench: --rounds huge": (["bench", "--rounds", "10000000000"], "must be from 1 to 1000"),
    "simulate: --object bogus": ([*SIM_OUT[:1], "--object", "bogus", *SIM_OUT[3:]],
                                 "unknown object 'bogus'"),
    "simulate: no --object": ([*SIM_OUT[:1], *SIM_OUT[3:]], "--object is required"),
    "simulate: --trajectory bogus": ([*SIM_OUT, "--trajectory", "bogus"],
                                     "unknown trajectory 'bogus'"),
    "simulate: --method bogus": ([*SIM_OUT, "--method", "bogus"], "invalid choice"),
    "simulate: --stiffness 1e300": ([*SIM_OUT, "--stiffness", "1e300"],
                                    "--stiffness must be <= 1e+09"),
    "simulate: --stiffness -1": ([*SIM_OUT, "--stiffness", "-1"], "--stiffness must be > 0"),
    "simulate: --stiffness nan": ([*SIM_OUT, "--stiffness", "nan"], "--stiffness must be > 0"),
    "simulate: --stiffness inf": ([*SIM_OUT, "--stiffness", "inf"], "--stiffness must be > 0"),
    "simulate: --stiffness needing too short sub-steps": (
        [*SIM_OUT, "--stiffness", "1e9", "--set", "plant.obj.mass=1e-6"],
        "the plant would need sub-steps of"),
    "simulate: --width 1e300": ([*SIM_OUT, "--width", "1e300"], "--width must be <= 2"),
    "simulate: --width 0": ([*SIM_OUT, "--width", "0"], "--width must be > 0"),
    "simulate: --width-estimate 1e300": ([*SIM_OUT, "--width-estimate", "1e300"],
                                         "--width-estimate must be <= 2"),
    "simulate: --force 1e300": ([*SIM_OUT, "--force", "1e300"], "--force must be <= 1e+09"),
    "simulate: --force -1": ([*SIM_OUT, "--force", "-1"], "--force must be >= 0"),
    "simulate: --duration 0": ([*SIM_OUT, "--duration", "0"], "--duration must be > 0"),
    "simulate: --duration 1e300": ([*SIM_OUT, "--duration", "1e300"],
                                   "--duration must be <= 3600"),
    "simulate: --duration x": ([*SIM_OUT, "--duration", "x"], "invalid float value: 'x'"),
    "simulate: --seed -1": ([*SIM_OUT, "--seed", "-1"], "--seed must be >= 0 and <="),
    "simulate: --seed 2**64": ([*SIM_OUT, "--seed", str(2**64)], "--seed must be >= 0 and <="),
    "simulate: --seed 1.5": ([*SIM_OUT, "--seed", "1.5"], "invalid int value: '1.5'"),
    "simulate: --set without =": ([*SIM_OUT, "--set", "bogus"], "--set expects NAME=VALUE"),
    "simulate: --set stiffness 1e300": ([*SIM_OUT, "--set", "plant.obj.stiffness=1e300"],
                                        "stiffness must be <= 1e+09"),
    "simulate: --set unknown field": ([*SIM_OUT, "--set", "plant.bogus=1"], "bogus"),
    "simulate: --param not a number": ([*SIM_OUT, "--param", "nnvsic.B=x"],
                                       "--param nnvsic.B: expected a number, got str"),
    "simulate: --param old name, not a number": ([*SIM_OUT, "--param", "nn_B=x"],
                                                 "--param nnvsic.B: expected a number"),
    "simulate: --param without =": ([*SIM_OUT, "--param", "nn_B"],
                                    "--param expects NAME=VALUE"),
    "simulate: --out a file": ([*SIM, "--out", "{file}"], "is a file, not a folder"),
    "simulate: --out below a file": ([*SIM, "--out", "{file}/x"], "lies below the file"),
    "simulate: --out holds a folder named like an output": (
        [*SIM, "--out", "{tmp}/holds_metrics"], "holds a folder metrics.json"),
    "simulate: missing config": ([*SIM_OUT, "--config", "{tmp}/none.toml"],
                                 "config file not found"),
    "simulate: missing object file": ([*SIM_OUT, "--object-file", "{tmp}/none.toml"],
                                      "object file not found"),
    "simulate: --render without mujoco": ([*SIM_OUT, "--render"], "--render needs"),
    "simulate: --render-every 0": ([*SIM_OUT, "--render-every", "0"],
                                   "--render-every must be > 0"),
    "campaign: --out a file": ([*CAMPAIGN, "--out", "{file}"], "is a file, not a folder"),
    "campaign: --jobs 0": ([*CAMPAIGN, "--out", "{tmp}/out", "--jobs", "0"],
                           "--jobs must be >= 1"),
    "campaign: --jobs 1000": ([*CAMPAIGN, "--out", "{tmp}/out", "--jobs", "1000"],
                              "--jobs must be <= 256"),
    "campaign: --seed -1": ([*CAMPAIGN, "--out", "{tmp}/out", "--seed", "-1"],
                            "--seed must be >= 0 and <="),
    "campaign: --objects bogus": ([*CAMPAIGN, "--out", "{tmp}/out", "--objects", "bogus"],
                                  "unknown object 'bogus'"),
    "campaign: --duration 1e300": ([*CAMPAIGN, "--out", "{tmp}/out", "--duration", "1e300"],
                                   "--duration must be <= 3600"),
    "campaign: empty --scheduler": ([*CAMPAIGN, "--out", "{tmp}/out", "--scheduler", " "],
                                    "--scheduler expects an address"),
    "campaign: --methods bogus": ([*CAMPAIGN, "--out", "{tmp}/out", "--methods", "bogus"],
                                  "invalid choice"),
    "sweep: --out below a file": ([*SWEEP, "--out", "{file}/x"], "lies below the file"),
    "sweep: --stiffness not a grid": ([*SWEEP, "--out", "{tmp}/out", "--stiffness", "1:2"],
                                      "--stiffness"),
    "sweep: --stiffness words": ([*SWEEP, "--out", "{tmp}/out", "--stiffness", "a:b:c"],
                                 "--stiffness"),
    "sweep: --width-error no points": ([*SWEEP, "--out", "{tmp}/out", "--width-error",
                                        "0:1:0"], "--width-error"),
    "sweep: --methods bogus": ([*SWEEP, "--out", "{tmp}/out", "--methods", "bogus"], "bogus"),
    "sweep: --trajectory bogus": ([*SWEEP, "--out", "{tmp}/out", "--trajectory", "bogus"],
                                  "unknown trajectory 'bogus'"),
    "sweep: --plant bogus": ([*SWEEP, "--out", "{tmp}/out", "--plant", "bogus"], "bogus"),
    "sweep: --seed -1": ([*SWEEP, "--out", "{tmp}/out", "--seed", "-1"], "--seed must be"),
    "sweep: --duration 0": ([*SWEEP, "--out", "{tmp}/out", "--duration", "0"],
                            "--duration must be in (0, 3600] s"),
    "rest-pose: --out a folder": ([*REST, "--out", "{tmp}"], "is a folder"),
    "rest-pose: --out in a missing folder": ([*REST, "--out", "{tmp}/none/x.toml"],
                                             "folder not found"),
    "rest-pose: --out a hostile file name": ([*REST, "--out", "{tmp}/a*b.toml"],
                                             "config file name: 'a*b.toml' is refused"),
    "rest-pose: --standoff -1": ([*REST, "--out", "{tmp}/x.toml", "--standoff", "-1"],
                                 "--standoff"),
    "rest-pose: --seed -1": ([*REST, "--out", "{tmp}/x.toml", "--seed", "-1"], "--seed"),
    "rest-pose: --object bogus": ([*REST, "--out", "{tmp}/x.toml", "--object", "bogus"],
                                  "unknown object 'bogus'"),
    "check: missing config": (["check", "--config", "{tmp}/none.toml"],
                              "config file not found"),
    # a scene whose name would run a command when make reads the generated fragment
    "simulate: scene name injects make": ([*SIM_OUT, "--backend", "c", "--config",
                                           "{tmp}/inject.toml"], "[scene] name: "),
    "campaign: scene name injects make": ([*CAMPAIGN, "--out", "{tmp}/out", "--config",
                                           "{tmp}/inject.toml"], "[scene] name: "),
    "generate: scene name injects make": (["generate", "--out", "{tmp}/out", "--config",
                                           "{tmp}/inject.toml"], "[scene] name: "),
    "export: scene name injects make": (["export", "--out", "{tmp}/out", "--config",
                                         "{tmp}/inject.toml"], "[scene] name: "),
    "check: scene name injects make": (["check", "--config", "{tmp}/inject.toml"],
                                       "[scene] name: "),
    "simulate: object label with a newline": (
        [*SIM_OUT[:1], "--object-file", "{tmp}/objects.toml", *SIM_OUT[3:]],
        "label: 'Ball\\n| x' is refused"),
    "check: --trajectory bogus": (["check", "--config", str(DEFAULT_CONFIG), "--trajectory",
                                   "bogus"], "unknown trajectory 'bogus'"),
    "check: --trajectory a missing file": (["check", "--config", str(DEFAULT_CONFIG),
                                            "--trajectory", "{tmp}/none.csv"],
                                           "cannot read the path file"),
    "rest-pose: --trajectory a folder": (["rest-pose", "--config", str(DEFAULT_CONFIG), "--out",
                                          "{tmp}/o.toml", "--trajectory", "{tmp}"],
                                         "the path is not a file"),
}


def _libm() -> str:
    """Path of the C math library this process has loaded (a shared library, not nnvsic's)."""
    try:
        maps = Path("/proc/self/maps").read_text().split()
    except OSError:
        return ""
    return next((w for w in maps if w.endswith("/libm.so.6")), "")


def run(argv: list[str]) -> int:
    """``main(argv)``; argparse's own errors exit through SystemExit (the status is kept)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


def _tree(folder: Path) -> dict[str, bytes | None]:
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


@pytest.mark.parametrize("case", BAD)
def test_every_user_mistake_is_one_line_exit_2_and_writes_nothing(
        case: str, tmp_path: Path, capfd: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    argv, expected = BAD[case]
    libm = _libm()
    if "{libm}" in argv and not libm:
        pytest.skip("no libm.so.6 found")
    (tmp_path / "file").write_text("not a folder\n")
    (tmp_path / "holds_h" / "nnvsic_model.h").mkdir(parents=True)
    (tmp_path / "holds_metrics" / "metrics.json").mkdir(parents=True)
    (tmp_path / "bad.toml").write_text("[scene\n")
    marker = tmp_path / "MARKER"  # a new file: the tree comparison below would show it
    (tmp_path / "inject.toml").write_text(DEFAULT_CONFIG.read_text().replace(
        'name = "default"', f'name = "x\\n$(shell touch {marker})\\n"'))
    (tmp_path / "objects.toml").write_text(
        '[objects.ball]\nsize = [0.1, 0.2, 0.1]\nstiffness = 1000.0\nmass = 0.1\n'
        'label = "Ball\\n| x"\n')
    monkeypatch.chdir(tmp_path)
    before = _tree(tmp_path)
    args = [a.format(tmp=tmp_path, file=tmp_path / "file", libm=libm) for a in argv]
    rc = run(args)
    err = capfd.readouterr().err
    lines = [ln for ln in err.splitlines() if not ln.startswith("nnvsic: note: ")]
    assert rc == 2, err
    assert len(lines) == 1, err
    assert lines[0].startswith("nnvsic: error: "), err
    assert expected in lines[0], lines[0]
    assert _tree(tmp_path) == before


def test_the_table_covers_every_subcommand() -> None:
    from modelgen.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    commands = set(sub.choices)  # type: ignore[arg-type]
    covered = {argv[0] for argv, _ in BAD.values() if argv}
    assert commands <= covered, commands - covered


# --- read-only folders, locks, whole writes ------------------------------------------------

def _read_only(folder: Path, on: bool) -> None:
    """Mode 555, or for root (who writes through any mode) the immutable flag."""
    if os.geteuid() == 0:
        subprocess.run(["chattr", "+i" if on else "-i", str(folder)], check=True)
    else:
        os.chmod(folder, 0o555 if on else 0o755)


@pytest.mark.parametrize("argv", [["generate"], ["export"], REST])
def test_a_read_only_out_is_one_line(argv: list[str], tmp_path: Path,
                                     capfd: pytest.CaptureFixture[str]) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    out = ro / ("x.toml" if argv is REST else "out")
    _read_only(ro, True)
    try:
        rc = main([*argv, "--out", str(out)])
    finally:
        _read_only(ro, False)
    err = capfd.readouterr().err.splitlines()
    assert rc == 2 and len(err) == 1, err
    assert err[0].startswith("nnvsic: error: --out ") and "read-only" in err[0], err
    assert list(ro.iterdir()) == []


@pytest.mark.parametrize("command", ["generate", "export"])
def test_a_second_run_into_the_same_out_is_refused(command: str, tmp_path: Path,
                                                   capfd: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    with OutputLock(out, "another run"):
        rc = main([command, "--out", str(out)])
        err = capfd.readouterr().err.splitlines()
        assert sorted(p.name for p in out.iterdir()) == [LOCK_NAME]
    assert rc == 2 and len(err) == 1, err
    assert f"--out {out} is in use by another nnvsic run (pid {os.getpid()})" in err[0]


def test_generate_writes_the_tree_whole_or_not_at_all(tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch,
                                                      capfd: pytest.CaptureFixture[str]
                                                      ) -> None:
    """A failure (here: the disk full at the fourth file) leaves no file of the new tree."""
    import modelgen.export.generate as gen

    calls = {"n": 0}
    real = gen.tempfile.mkstemp

    def failing(*args: object, **kwargs: object) -> tuple[int, str]:
        calls["n"] += 1
        if calls["n"] == 4:
            raise OSError(28, "No space left on device")
        return real(*args, **kwargs)  # type: ignore[call-overload]

    monkeypatch.setattr(gen.tempfile, "mkstemp", failing)
    out = tmp_path / "new"
    assert main(["generate", "--out", str(out)]) == 2
    err = capfd.readouterr().err.splitlines()
    assert err == [f"nnvsic: error: --out {out}: cannot write: No space left on device"]
    assert not out.exists()
    # into a folder that holds an earlier tree: every earlier file is left as it was
    old = tmp_path / "old"
    old.mkdir()
    (old / "nnvsic_model.h").write_text("earlier\n")
    calls["n"] = 0
    assert main(["generate", "--out", str(old)]) == 2
    assert sorted(p.name for p in old.iterdir()) == ["nnvsic_model.h"]
    assert (old / "nnvsic_model.h").read_text() == "earlier\n"


def test_sigint_is_held_off_while_files_are_renamed() -> None:
    """commit_files renames under sigint_held: a Ctrl-C then waits for the last rename."""
    from modelgen.files import sigint_held

    reached = False
    with pytest.raises(KeyboardInterrupt):
        with sigint_held():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            reached = True
    assert reached


def test_rest_pose_leaves_no_temporary_file(tmp_path: Path,
                                            capfd: pytest.CaptureFixture[str]) -> None:
    """``--out`` names a folder: refused before the solve, and no OUT.tmp is left behind."""
    (tmp_path / "cfg.toml").mkdir()
    assert main([*REST, "--out", str(tmp_path / "cfg.toml")]) == 2
    assert [p.name for p in tmp_path.iterdir()] == ["cfg.toml"]


# --- SIGINT stops a campaign -------------------------------------------------------------

@needs_lib
@pytest.mark.parametrize("jobs", [1, 2])
def test_sigint_stops_a_campaign_within_2_s_and_keeps_it_clearly_incomplete(
        tmp_path: Path, jobs: int) -> None:
    import psutil

    out = tmp_path / "camp"
    argv = ["campaign", "--out", str(out), "--duration", "3", "--jobs", str(jobs), "--quiet",
            "--objects", "balloon", "plastic", "--no-variants"]
    proc = subprocess.Popen([*NNVSIC, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=Path(__file__).parents[1], start_new_session=True)
    try:
        t0 = time.time()
        while len([p for p in (out / "cases").glob("*.json") if p.name != "_run.json"]) < 2:
            assert time.time() - t0 < 240, "no case finished"
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        kids = psutil.Process(proc.pid).children(recursive=True)
        t1 = time.time()
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C in a terminal does
        _, stderr = proc.communicate(timeout=30)
        took = time.time() - t1
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    assert took < 2.0, took
    lines = [ln for ln in stderr.splitlines() if not ln.startswith("nnvsic: note: ")]
    assert len(lines) == 1 and lines[0].startswith("nnvsic: interrupted: "), stderr
    assert "incomplete" in lines[0] and "--resume" in lines[0]
    time.sleep(0.3)
    alive = [k for k in kids if k.is_running() and k.status() != psutil.STATUS_ZOMBIE
             and "resource_tracker" not in " ".join(k.cmdline())]
    assert alive == []
    assert sorted(p.name for p in out.iterdir()) == ["cases"]  # no table, results or plots
    run = json.loads((out / "cases" / "_run.json").read_text())
    assert run["state"] == "interrupted"


def test_out_a_dangling_symlink_says_so(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    link = tmp_path / "pkg"
    link.symlink_to(tmp_path / "gone")
    for cmd in (["export", "--out", str(link)], ["generate", "--out", str(link)]):
        assert main(cmd) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "is a symbolic link to" in err and "not exist" in err
    assert link.is_symlink() and not (tmp_path / "gone").exists()


@pytest.mark.skipif(shutil.which("cmake") is None, reason="needs cmake")
def test_the_printed_build_command_runs_in_a_folder_with_spaces(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "my dir" / "pkg $(touch HACKED)"  # CMake itself takes no ";" in a path
    assert main(["export", "--out", str(out)]) == 0
    line = next(ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("build: "))
    command = line[len("build: "):].replace("PREFIX", shlex.quote(str(tmp_path / "inst")))
    subprocess.run(["bash", "-c", command], cwd=tmp_path, check=True, capture_output=True)
    assert (tmp_path / "inst" / "include" / "nnvsic.h").is_file()
    assert not (tmp_path / "HACKED").exists()


def test_version_prints_the_package_version(capsys: pytest.CaptureFixture[str]) -> None:
    import modelgen

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"nnvsic {modelgen.__version__}"
