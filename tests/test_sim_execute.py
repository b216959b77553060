"""The executor and the output folders: progress, lock, staged writes, case store, Dask, SIGINT.

The Dask tests start a local cluster of 2 worker processes (a few seconds each); the SIGINT
tests run the real command line in a subprocess and send it SIGINT.
"""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from modelgen.cli import main
from modelgen.errors import NnvsicError
from modelgen.experiments.execute import Progress, controller_for, run_tasks
from modelgen.experiments.store import CaseStore
from modelgen.files import LOCK_NAME, OutputLock, Staging, check_out
from modelgen.resources import default_library

NNVSIC = [sys.executable, "-m", "modelgen.cli"]
DEFAULT_LIBRARY = default_library()
needs_lib = pytest.mark.skipif(DEFAULT_LIBRARY is None or not DEFAULT_LIBRARY.exists(),
                               reason="needs make build")


def _square(x: int) -> int:
    return x * x


def _sigint_disposition(_: int) -> str:
    return str(signal.getsignal(signal.SIGINT))


def _slow_square(x: int) -> int:
    time.sleep(0.05)
    return x * x


# --- progress -----------------------------------------------------------------------------

class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_lines_when_not_a_terminal() -> None:
    buf = io.StringIO()
    bar = Progress(20, 2, stream=buf, every=6)
    bar.start()
    for _ in range(18):
        bar.advance()
    lines = buf.getvalue().splitlines()
    assert lines[0] == "nnvsic: 18 cases to run (2 done earlier)"
    assert [ln.split(" cases")[0] for ln in lines[1:]] == ["nnvsic: 8/20", "nnvsic: 14/20",
                                                          "nnvsic: 20/20"]
    assert "left" in lines[1] and "left" not in lines[-1]


def test_progress_bar_on_a_terminal_and_quiet() -> None:
    tty = _Tty()
    bar = Progress(4, 1, stream=tty)
    bar.start()
    assert tty.getvalue().startswith("\r[") and "1/4 cases" in tty.getvalue()
    bar.advance()
    assert tty.getvalue().startswith("\r[") and "2/4 cases" in tty.getvalue()
    assert "about" in tty.getvalue()  # time left, from the one case run here
    bar.advance(2)
    assert tty.getvalue().endswith("\n")
    quiet = _Tty()
    q = Progress(4, stream=quiet, enabled=False)
    q.advance(4)
    assert quiet.getvalue() == ""


def test_progress_time_left_counts_only_cases_run_here() -> None:
    bar = Progress(10, 8, stream=io.StringIO())
    assert bar.left_s() is None  # nothing run yet: resumed cases give no rate
    bar.t0 -= 4.0
    bar.advance()
    left = bar.left_s()
    assert left is not None and 3.9 < left < 4.5  # 4 s for 1 case, 1 case left


# --- output folder checks -----------------------------------------------------------------

def test_check_out_refuses_a_file_a_path_below_a_file_and_a_folder_named_like_an_output(
        tmp_path: Path) -> None:
    f = tmp_path / "f"
    f.write_text("x")
    with pytest.raises(NnvsicError, match="is a file"):
        check_out(f)
    with pytest.raises(NnvsicError, match="lies below the file"):
        check_out(f / "sub" / "dir")
    d = tmp_path / "d"
    (d / "metrics.json").mkdir(parents=True)
    with pytest.raises(NnvsicError, match="holds a folder metrics.json"):
        check_out(d, ("metrics.json",))
    check_out(tmp_path / "new" / "deeper")  # a folder to be made is fine
    assert not (tmp_path / "new").exists()


def test_read_only_out_is_refused_with_one_line(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    """Read-only: mode 555, or for root (who writes through any mode) the immutable flag."""
    ro = tmp_path / "ro"
    ro.mkdir()
    root = os.geteuid() == 0
    if root:
        subprocess.run(["chattr", "+i", str(ro)], check=True)
    else:
        os.chmod(ro, 0o555)
    try:
        for out in (ro, ro / "x" / "y"):
            rc = main(["simulate", "--object", "plastic", "--trajectory", "circle", "--method",
                       "cic", "--backend", "python", "--duration", "0.01", "--out", str(out)])
            assert rc == 2
            assert capsys.readouterr().err.splitlines() == [
                f"nnvsic: error: --out {out}: {ro} is read-only"]
            assert list(ro.iterdir()) == []
    finally:
        if root:
            subprocess.run(["chattr", "-i", str(ro)], check=True)
        else:
            os.chmod(ro, 0o755)


# --- lock ---------------------------------------------------------------------------------

def test_lock_refuses_a_second_owner_and_detects_a_stale_lock(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b"
    first = OutputLock(out, "test")
    first.acquire()
    text = (out / LOCK_NAME).read_text()
    assert text.startswith(f"pid {os.getpid()} ")
    with pytest.raises(NnvsicError, match=f"in use by another nnvsic run \\(pid {os.getpid()}\\)"):
        OutputLock(out, "test").acquire()
    first.release()
    assert not (out / LOCK_NAME).exists()
    # a lock file left by a killed run: its pid is dead and no flock holds it
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()
    (out / LOCK_NAME).write_text(f"pid {dead} host x simulate\n")
    with OutputLock(out, "again"):
        assert (out / LOCK_NAME).read_text().startswith(f"pid {os.getpid()} ")
    assert not (out / LOCK_NAME).exists()


def test_lock_removes_the_folders_it_made_when_the_run_fails(tmp_path: Path) -> None:
    out = tmp_path / "x" / "y"
    with pytest.raises(RuntimeError), OutputLock(out, "test"):
        raise RuntimeError("boom")
    assert not (tmp_path / "x").exists()


def _wait_for(path: Path, timeout: float) -> None:
    t0 = time.time()
    while not path.exists():
        if time.time() - t0 > timeout:
            raise AssertionError(f"{path} did not appear within {timeout} s")
        time.sleep(0.05)


def test_second_simulate_into_the_same_out_is_refused_and_sigint_writes_nothing(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sim"
    argv = ["simulate", "--object", "plastic", "--trajectory", "circle", "--method", "cic",
            "--backend", "python", "--duration", "60", "--out", str(out)]
    proc = subprocess.Popen([*NNVSIC, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=Path(__file__).parents[1])
    try:
        _wait_for(out / LOCK_NAME, 120)
        time.sleep(0.5)
        assert main(argv) == 2
        err = capsys.readouterr().err.splitlines()
        assert err == [f"nnvsic: error: --out {out} is in use by another nnvsic run "
                       f"(pid {proc.pid}); wait for it to end or choose another --out"]
        t0 = time.time()
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=10)
        assert time.time() - t0 < 2.0
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130
    assert stderr.splitlines() == [f"nnvsic: interrupted: nothing written into {out}"]
    assert not out.exists()  # the folder was made by the run: removed again


# --- staging ------------------------------------------------------------------------------

def test_staging_moves_files_and_folders_and_leaves_nothing_on_failure(tmp_path: Path) -> None:
    (tmp_path / "traces").mkdir()
    (tmp_path / "traces" / "old.csv").write_text("old")
    (tmp_path / "table.md").write_text("old table")
    with Staging(tmp_path) as st:
        (st.path / "table.md").write_text("new table")
        (st.path / "traces").mkdir()
        (st.path / "traces" / "new.csv").write_text("new")
        st.commit(last=("table.md",))
    assert (tmp_path / "table.md").read_text() == "new table"
    assert [p.name for p in (tmp_path / "traces").iterdir()] == ["new.csv"]
    assert not list(tmp_path.glob(".staging-*"))
    with pytest.raises(KeyboardInterrupt), Staging(tmp_path) as st:
        (st.path / "table.md").write_text("half")
        raise KeyboardInterrupt
    assert (tmp_path / "table.md").read_text() == "new table"
    assert not list(tmp_path.glob(".staging-*"))


def test_staging_refuses_a_folder_where_a_file_goes_before_moving_anything(
        tmp_path: Path) -> None:
    (tmp_path / "b.png").mkdir()
    with pytest.raises(NnvsicError, match="holds a folder b.png where an output file goes"), \
            Staging(tmp_path) as st:
        (st.path / "a.txt").write_text("a")
        (st.path / "b.png").write_text("b")
        st.commit()
    assert not (tmp_path / "a.txt").exists()


# --- case store ---------------------------------------------------------------------------

def test_case_store_keeps_valid_cases_and_rejects_broken_ones(tmp_path: Path) -> None:
    store = CaseStore(tmp_path, "sweep", {"a": 1})
    store.open(resume=False)
    store.put("c1", {"metrics": {"x": 1.5}})
    store.put("c2", {"metrics": {}}, np.arange(6.0).reshape(2, 3))
    store.put("c3", {"metrics": {}})
    got = store.get("c2")
    assert got is not None and got[1] is not None and got[1].shape == (2, 3)
    assert store.get("c1") == ({"metrics": {"x": 1.5}}, None)
    (store.folder / "c3.json").write_text('{"format": 1, "case": "c3", "rec')  # truncated
    assert store.get("c3") is None
    (store.folder / "c2.npy").unlink()
    assert store.get("c2") is None
    assert store.get("missing") is None
    doc = json.loads((store.folder / "c1.json").read_text())
    doc["case"] = "other"
    (store.folder / "c1.json").write_text(json.dumps(doc))
    assert store.get("c1") is None
    assert not list(store.folder.glob("*.tmp"))


def test_case_store_refuses_a_resume_with_other_settings_and_a_fresh_run_over_an_unfinished_one(
        tmp_path: Path) -> None:
    store = CaseStore(tmp_path, "sweep", {"grid": [1, 2], "seed": 0})
    store.open(resume=False)
    store.put("c1", {"metrics": {}})
    store.set_state("interrupted")
    with pytest.raises(NnvsicError, match=r"other settings \(grid: \[1, 2\] there, \[1, 3\] now"):
        CaseStore(tmp_path, "sweep", {"grid": [1, 3], "seed": 0}).open(resume=True)
    with pytest.raises(NnvsicError, match="holds an unfinished run .1 case results"):
        CaseStore(tmp_path, "sweep", {"grid": [1, 2], "seed": 0}).open(resume=False)
    with pytest.raises(NnvsicError, match="holds a sweep run, not a campaign"):
        CaseStore(tmp_path, "campaign", {"grid": [1, 2], "seed": 0}).open(resume=True)
    again = CaseStore(tmp_path, "sweep", {"grid": [1, 2], "seed": 0})
    again.open(resume=True)
    assert again.get("c1") is not None
    again.set_state("complete")
    fresh = CaseStore(tmp_path, "sweep", {"grid": [9], "seed": 0})
    fresh.open(resume=False)  # a finished run is replaced by a fresh one
    assert fresh.get("c1") is None


# --- controller cache ---------------------------------------------------------------------

def test_controller_is_built_once_per_process_and_params_are_put_back() -> None:
    ctrl, reused = controller_for("python", "vsic", None)
    p0 = ctrl.params.copy()
    changed = p0.copy()
    changed[ctrl.layout.params.offsets["force_f_d"]] += 1.0
    ctrl.params = changed
    again, reused2 = controller_for("python", "vsic", None)
    assert again is ctrl and reused2 and not reused
    np.testing.assert_array_equal(again.params, p0)


# --- executors ----------------------------------------------------------------------------

def test_serial_and_local_cluster_give_the_same_results() -> None:
    got: dict[str, dict[int, int]] = {"serial": {}, "dask": {}}
    for mode, jobs in (("serial", 1), ("dask", 2)):
        run_tasks(list(range(7)), _square, jobs=jobs,
                  on_result=lambda t, r, m=mode: got[m].__setitem__(t, r))  # type: ignore[misc]
    assert got["serial"] == got["dask"] == {k: k * k for k in range(7)}


def test_local_workers_ignore_sigint_and_this_process_does_not() -> None:
    """Ctrl-C in a terminal signals the whole group: only this process must act on it."""
    got: dict[int, str] = {}
    run_tasks([0, 1, 2], _sigint_disposition, jobs=2, on_result=got.__setitem__)
    assert set(got.values()) == {str(signal.SIG_IGN)}
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_existing_scheduler_runs_the_tasks() -> None:
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        out: dict[int, int] = {}
        run_tasks(list(range(5)), _slow_square, scheduler=cluster.scheduler_address,
                  on_result=out.__setitem__)
    assert out == {k: k * k for k in range(5)}


@needs_lib
def test_sweep_command_on_an_existing_cluster(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    from distributed import LocalCluster

    out = tmp_path / "sw"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        rc = main(["sweep", "--out", str(out), "--methods", "cic,vsic", "--stiffness",
                   "1000:1000:1", "--width-error", "0:0:1", "--duration", "0.5", "--quiet",
                   "--scheduler", cluster.scheduler_address])
    assert rc == 0, capsys.readouterr().err
    assert "2 cases" in capsys.readouterr().out
    pids = {json.loads(p.read_text())["record"]["worker"]["pid"]
            for p in (out / "cases").glob("*_k*.json")}
    assert os.getpid() not in pids  # the cases ran on the cluster's workers
    assert (out / "sweep.csv").read_text().count("\n") == 3


def test_unreachable_scheduler_is_one_line(capsys: pytest.CaptureFixture[str],
                                           tmp_path: Path) -> None:
    rc = main(["sweep", "--out", str(tmp_path / "s"), "--methods", "cic", "--stiffness",
               "500:500:1", "--width-error", "0:0:1", "--duration", "0.5", "--quiet",
               "--scheduler", "tcp://127.0.0.1:9"])
    err = capsys.readouterr().err.splitlines()
    assert rc == 2
    assert len(err) == 1 and err[0].startswith(
        "nnvsic: error: --scheduler tcp://127.0.0.1:9: cannot reach the Dask scheduler")
    assert not (tmp_path / "s").exists()


# --- SIGINT on the real command line ------------------------------------------------------

@needs_lib
@pytest.mark.parametrize("jobs", [1, 2])
def test_sigint_stops_a_sweep_within_2_s_and_keeps_resumable_cases(tmp_path: Path,
                                                                   jobs: int) -> None:
    import psutil

    out = tmp_path / "sw"
    argv = ["sweep", "--out", str(out), "--methods", "cic,vsic", "--stiffness", "500:5000:3",
            "--width-error", "-0.01:0.01:3", "--duration", "3", "--jobs", str(jobs), "--quiet"]
    # its own process group, and SIGINT to the whole group: what Ctrl-C in a terminal does
    proc = subprocess.Popen([*NNVSIC, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=Path(__file__).parents[1], start_new_session=True)
    try:
        t0 = time.time()
        while len(list((out / "cases").glob("*_k*.json"))) < 2:
            assert time.time() - t0 < 180, "no case finished"
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        kids = psutil.Process(proc.pid).children(recursive=True)
        t1 = time.time()
        os.killpg(proc.pid, signal.SIGINT)
        _, stderr = proc.communicate(timeout=20)
        took = time.time() - t1
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130
    assert took < 2.0, took
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("nnvsic: interrupted: ")
    assert "rerun with --resume" in lines[0]
    time.sleep(0.3)
    alive = [k for k in kids if k.is_running() and k.status() != psutil.STATUS_ZOMBIE
             and "resource_tracker" not in " ".join(k.cmdline())]
    assert alive == []
    assert not (out / "sweep.csv").exists() and not list(out.glob("*.png"))
    assert json.loads((out / "cases" / "_run.json").read_text())["state"] == "interrupted"
    assert not (out / LOCK_NAME).exists()
    kept = {p.name: p.read_bytes() for p in (out / "cases").glob("*_k*.json")}
    assert 2 <= len(kept) < 18
    # resume: only the missing cases run, the kept ones are left as they were
    assert main([*argv[:-3], "--jobs", "1", "--quiet", "--resume"]) == 0
    after = {p.name: p.read_bytes() for p in (out / "cases").glob("*_k*.json")}
    assert len(after) == 18
    assert all(after[k] == v for k, v in kept.items())
    assert (out / "sweep.csv").exists()


def test_sigint_while_simulate_writes_leaves_nothing(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """SIGINT after metrics.json and trace.csv are written, during the plots."""
    from modelgen.experiments import plots

    def interrupted(*args: object, **kwargs: object) -> list[Path]:
        raise KeyboardInterrupt

    monkeypatch.setattr(plots, "case_plots", interrupted)
    out = tmp_path / "sim"
    rc = main(["simulate", "--object", "plastic", "--trajectory", "circle", "--method", "cic",
               "--backend", "python", "--duration", "0.05", "--out", str(out)])
    assert rc == 130
    err = capsys.readouterr().err.splitlines()  # the preset's note, then the interruption
    assert err[-1] == f"nnvsic: interrupted: nothing written into {out}"
    assert all(line.startswith("nnvsic: note: ") for line in err[:-1])
    assert not out.exists()
    # into a folder that holds an earlier run: the earlier files stay as they were
    out.mkdir()
    (out / "metrics.json").write_text("earlier")
    assert main(["simulate", "--object", "plastic", "--trajectory", "circle", "--method", "cic",
                 "--backend", "python", "--duration", "0.05", "--out", str(out)]) == 130
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json"]
    assert (out / "metrics.json").read_text() == "earlier"


@needs_lib
def test_sigint_while_the_sweep_writes_its_files_keeps_the_cases(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    from modelgen.experiments import plots

    def interrupted(*args: object, **kwargs: object) -> list[Path]:
        raise KeyboardInterrupt

    monkeypatch.setattr(plots, "sweep_maps", interrupted)
    out = tmp_path / "sw"
    argv = ["sweep", "--out", str(out), "--methods", "cic", "--stiffness", "1000:1000:1",
            "--width-error", "0:0:1", "--duration", "0.5", "--jobs", "1", "--quiet"]
    assert main(argv) == 130
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "1 finished cases kept" in err[0]
    assert sorted(p.name for p in out.iterdir()) == ["cases"]  # no sweep.csv, no staging
    monkeypatch.undo()
    assert main([*argv, "--resume"]) == 0
    assert (out / "sweep.csv").exists() and (out / "tracked.png").exists()


@needs_lib
@pytest.mark.parametrize("unbuffered", [False, True])
def test_stdout_closed_early_is_not_a_traceback(unbuffered: bool) -> None:
    """``nnvsic poses | head -0``: the reader is gone before the first line.

    Buffered (a user's default: Python block-buffers a pipe) the broken pipe shows only when
    the output is flushed, at the end; unbuffered (PYTHONUNBUFFERED) at the first write.
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    if unbuffered:
        env["PYTHONUNBUFFERED"] = "1"
    proc = subprocess.Popen([*NNVSIC, "poses"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            cwd=Path(__file__).parents[1], env=env)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0, err
    assert "Traceback" not in err and "BrokenPipe" not in err
