"""Runs on a shared Dask scheduler: results never cross, and a failing scheduler fails loudly.

The worker's folder never matters; a scheduler that fails (nothing Dask at the port, no live
worker) is one line.

One module-wide cluster (a scheduler and one worker process on 127.0.0.1) runs in a
subprocess started in a folder that holds its own, different ``my.toml``; the sweeps run as
the real command line. The fake servers are threads of this process.
"""

from __future__ import annotations

import contextlib
import csv
import http.server
import json
import os
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from modelgen.cli import main
from modelgen.config import DEFAULT_CONFIG
from modelgen.errors import NnvsicError
from modelgen.experiments.execute import (
    ClusterError,
    Executor,
    SceneFiles,
    controller_for,
    probe_scheduler,
)
from modelgen.experiments.store import CaseStore, run_stored
from modelgen.resources import default_library

ROOT = Path(__file__).resolve().parents[1]
NNVSIC = [sys.executable, "-m", "modelgen.cli"]
DEFAULT_LIBRARY = default_library()
needs_lib = pytest.mark.skipif(DEFAULT_LIBRARY is None or not DEFAULT_LIBRARY.exists(),
                               reason="needs make build")

CLUSTER = """
import sys
from distributed import LocalCluster
c = LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                 dashboard_address=None,
                 scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
print(c.scheduler_address, flush=True)
sys.stdin.read()
c.close()
"""

SMALL = ["--stiffness", "500:5000:3", "--width-error", "0:0:1", "--duration", "1", "--quiet",
         "--no-figures"]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def _scene(folder: Path, dt: str) -> Path:
    """A copy of the default scene with ``[scene] dt = dt`` and arm 1's URDF beside it."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "arm.urdf").write_bytes(
        (DEFAULT_CONFIG.parent.parent / "urdf" / "nnvsic_arm9.urdf").read_bytes())
    text = DEFAULT_CONFIG.read_text().replace("dt = 0.005", f"dt = {dt}")
    text = text.replace('urdf = "package:nnvsic_arm9.urdf"', 'urdf = "arm.urdf"', 1)
    assert 'urdf = "arm.urdf"' in text and f"dt = {dt}" in text
    (folder / "my.toml").write_text(text)
    return folder / "my.toml"


PATH_TEXT = "t,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0,0\n1,0.005,0,0.01,0,0,0\n1.5,0.005,0,0.01,0,0,0\n"
"""A path file (my.csv) within the default scene's limits."""


def _objects(folder: Path, stiffness: float) -> Path:
    """objs.toml: one user object, ``box``, of the given stiffness."""
    path = folder / "objs.toml"
    path.write_text(f'[objects.box]\nlabel = "my box"\nsize = [0.2, 0.22, 0.2]\n'
                    f"stiffness = {stiffness}\nmass = 0.3\n")
    return path


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, Path]]:
    """(scheduler address, the worker's folder).

    The worker's folder holds a my.toml with dt = 0.004, an objs.toml whose box has another
    stiffness (800 N/m), and neither arm.urdf nor my.csv.
    """
    wdir = tmp_path_factory.mktemp("worker")
    _scene(wdir, "0.004")
    (wdir / "arm.urdf").unlink()
    _objects(wdir, 800.0)
    proc = subprocess.Popen([sys.executable, "-c", CLUSTER], cwd=wdir, env=_env(),
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stdin is not None
    address = proc.stdout.readline().strip()
    assert address.startswith("tcp://127.0.0.1:"), address
    try:
        yield address, wdir
    finally:
        proc.stdin.close()
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:  # pragma: no cover - a stuck cluster
            proc.kill()
            proc.wait()


def _rows(path: Path) -> list[dict[str, str]]:
    """sweep.csv without ``wall_time_s`` (the one column that differs between two runs)."""
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        r.pop("wall_time_s")
    return rows


@needs_lib
def test_two_concurrent_sweeps_on_one_scheduler_keep_their_results(
        cluster: tuple[str, Path], tmp_path: Path) -> None:
    address, _ = cluster
    runs = {"cic": tmp_path / "cic", "vsic": tmp_path / "vsic"}
    procs = [subprocess.Popen([*NNVSIC, "sweep", "--out", str(out), "--methods", m, *SMALL,
                               "--scheduler", address], env=_env(), stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
             for m, out in runs.items()]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    for m, out in runs.items():
        twin = tmp_path / f"{m}-alone"
        assert main(["sweep", "--out", str(twin), "--methods", m, *SMALL, "--jobs", "1"]) == 0
        got = _rows(out / "sweep.csv")
        assert {r["method"] for r in got} == {m}
        assert got == _rows(twin / "sweep.csv")
        for case in (out / "cases").glob(f"{m}_k*.json"):
            assert json.loads(case.read_text())["record"]["case"]["method"] == m


_HOLD = threading.Event()


def _tagged(task: tuple[str, int]) -> tuple[str, int]:
    """A task of run ``task[0]``; it waits for :data:`_HOLD` (the worker is a thread here)."""
    _HOLD.wait(30)
    return task


def test_two_runs_with_the_same_case_numbers_never_share_a_key() -> None:
    """Run B submits while run A's tasks of the same numbers are still queued.

    With one key per case number, B would be handed A's results.
    """
    from distributed import LocalCluster

    _HOLD.clear()
    got: dict[str, list[tuple[str, int]]] = {"a": [], "b": []}

    def run(tag: str, ex: Executor) -> None:
        ex.run([(tag, k) for k in range(3)], _tagged,
               on_result=lambda task, result: got[tag].append(result))

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp://",
                      host="127.0.0.1", dashboard_address=None) as lc, \
            Executor(scheduler=lc.scheduler_address) as ex_a, \
            Executor(scheduler=lc.scheduler_address) as ex_b:
        first = threading.Thread(target=run, args=("a", ex_a))
        first.start()
        deadline = time.monotonic() + 30
        while len(lc.scheduler.tasks) < 3 and time.monotonic() < deadline:
            time.sleep(0.02)
        threading.Timer(1.0, _HOLD.set).start()  # after B has submitted its tasks
        run("b", ex_b)
        first.join(30)
    assert sorted(got["a"]) == [("a", k) for k in range(3)]
    assert sorted(got["b"]) == [("b", k) for k in range(3)]
    (id_a,), (id_b,) = ex_a.run_ids, ex_b.run_ids
    assert id_a != id_b


def test_a_relative_config_is_the_clients_not_the_workers(
        cluster: tuple[str, Path], tmp_path: Path) -> None:
    """The worker's folder holds another my.toml (dt = 0.004), no arm.urdf and no my.csv."""
    address, wdir = cluster
    here = tmp_path / "client"
    _scene(here, "0.005")
    (here / "my.csv").write_text(PATH_TEXT)
    common = ["--methods", "cic", *SMALL, "--backend", "python", "--config", "my.toml",
              "--trajectory", "my.csv"]
    theirs = _scene(tmp_path / "w", "0.004").parent  # the worker's my.toml, with the URDF
    (theirs / "my.csv").write_text(PATH_TEXT)
    assert (theirs / "my.toml").read_text() == (wdir / "my.toml").read_text()
    for out, extra, cwd in (("remote", ["--scheduler", address], here),
                            ("alone", ["--jobs", "1"], here),
                            ("worker-scene", ["--jobs", "1"], theirs)):
        r = subprocess.run([*NNVSIC, "sweep", "--out", str(tmp_path / out), *common, *extra],
                           cwd=cwd, env=_env(), capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
    remote = _rows(tmp_path / "remote" / "sweep.csv")
    assert remote == _rows(tmp_path / "alone" / "sweep.csv")
    assert remote != _rows(tmp_path / "worker-scene" / "sweep.csv")  # the test can tell
    pids = {json.loads(p.read_text())["record"]["worker"]["pid"]
            for p in (tmp_path / "remote" / "cases").glob("cic_k*.json")}
    assert len(pids) == 1 and os.getpid() not in pids


def _cases(out: Path) -> list[dict[str, object]]:
    """results.json's cases without the wall time (the one value that differs)."""
    cases = json.loads((out / "results.json").read_text())["cases"]
    for c in cases:
        c["metrics"].pop("wall_time_s")
    return list(cases)


@needs_lib
def test_a_campaign_reads_its_config_path_and_object_files_where_it_runs(
        cluster: tuple[str, Path], tmp_path: Path) -> None:
    """Relative --config, --object-file and path file: the client's, never the worker's."""
    address, wdir = cluster
    here = tmp_path / "client"
    _scene(here, "0.005")
    (here / "my.csv").write_text(PATH_TEXT)
    _objects(here, 3000.0)
    common = ["--config", "my.toml", "--object-file", "objs.toml", "--objects", "box",
              "--trajectories", "my.csv", "--methods", "cic", "--no-variants", "--duration",
              "1", "--quiet"]
    theirs = tmp_path / "w"  # the client's files but the worker's objs.toml
    _scene(theirs, "0.005")
    (theirs / "my.csv").write_text(PATH_TEXT)
    (theirs / "objs.toml").write_text((wdir / "objs.toml").read_text())
    for out, extra, cwd in (("remote", ["--scheduler", address], here),
                            ("alone", ["--jobs", "1"], here),
                            ("worker-objects", ["--jobs", "1"], theirs)):
        r = subprocess.run([*NNVSIC, "campaign", "--out", str(tmp_path / out), *common,
                            *extra], cwd=cwd, env=_env(), capture_output=True, text=True,
                           timeout=300)
        assert r.returncode == 0, r.stderr
    remote = _cases(tmp_path / "remote")
    assert len(remote) == 1 and remote[0]["trajectory"] == "my.csv"
    assert remote == _cases(tmp_path / "alone")
    assert remote != _cases(tmp_path / "worker-objects")  # the test can tell
    workers = [json.loads(p.read_text())["record"]["worker"]
               for p in (tmp_path / "remote" / "cases").glob("*.json") if p.name != "_run.json"]
    assert len(workers) == 1 and workers[0]["pid"] != os.getpid()


def test_scene_files_carry_the_urdf_when_the_worker_lacks_it(tmp_path: Path) -> None:
    cfg_path = _scene(tmp_path / "a", "0.005")
    files = SceneFiles.read(cfg_path)
    (tmp_path / "a" / "arm.urdf").unlink()
    cfg_path.write_text("not toml at all [")  # the worker never reads the config path
    cfg = files.scene()
    assert cfg.digest == files.digest
    assert cfg.urdf_paths[0] != tmp_path / "a" / "arm.urdf" and cfg.urdf_paths[0].is_file()
    ctrl, reused = controller_for("python", "cic", files)
    assert not reused and ctrl.cfg.scene.dt == 0.005


# --- schedulers that fail --------------------------------------------------------------------

class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: object) -> None:  # noqa: A002 - the base's name
        pass


@contextlib.contextmanager
def _http_server() -> Iterator[int]:
    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _QuietHandler)
    t = threading.Thread(target=srv.serve_forever, daemon=True)
    t.start()
    try:
        yield srv.server_address[1]
    finally:
        srv.shutdown()
        srv.server_close()


@contextlib.contextmanager
def _banner_server(banner: bytes) -> Iterator[int]:
    """Accepts, sends ``banner`` at once and keeps the connection open (as sshd, smtpd)."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen()
    sock.settimeout(0.2)
    stop = threading.Event()
    conns: list[socket.socket] = []

    def serve() -> None:
        while not stop.is_set():
            try:
                c, _ = sock.accept()
            except OSError:
                continue
            c.sendall(banner)
            conns.append(c)

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    try:
        yield sock.getsockname()[1]
    finally:
        stop.set()
        t.join()
        for c in conns:
            c.close()
        sock.close()


SERVERS = {
    "http": lambda: _http_server(),
    "ssh-banner": lambda: _banner_server(b"SSH-2.0-OpenSSH_9.2p1 Debian-2\r\n"),
    "binary-banner": lambda: _banner_server(b"\xff" * 64),
}


@pytest.mark.parametrize("kind", sorted(SERVERS))
def test_a_port_without_a_dask_scheduler_is_one_line_exit_2(kind: str, tmp_path: Path) -> None:
    """The command line, in a subprocess (a hang is a failure, not a stuck test run)."""
    with SERVERS[kind]() as port:
        address = f"tcp://127.0.0.1:{port}"
        t0 = time.monotonic()
        try:
            r = subprocess.run([*NNVSIC, "sweep", "--out", str(tmp_path / "s"), "--methods",
                                "cic", "--stiffness", "500:500:1", "--width-error", "0:0:1",
                                "--duration", "0.5", "--quiet", "--scheduler", address],
                               env=_env(), capture_output=True, text=True, timeout=60)
        except subprocess.TimeoutExpired:
            pytest.fail(f"--scheduler at a {kind} server: no exit within 60 s")
        elapsed = time.monotonic() - t0
    err = r.stderr.splitlines()
    # the probe's 10 s and the command's start, with room for a loaded machine
    assert elapsed < 25.0, elapsed
    assert r.returncode == 2, r.stderr
    assert len(err) == 1, err
    assert err[0].startswith(f"nnvsic: error: --scheduler {address}: cannot reach the Dask "
                             "scheduler ("), err
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize("kind", sorted(SERVERS))
def test_the_probe_gives_up_within_its_timeout(kind: str) -> None:
    with SERVERS[kind]() as port:
        t0 = time.monotonic()
        with pytest.raises(NnvsicError, match="cannot reach the Dask scheduler"):
            probe_scheduler(f"tcp://127.0.0.1:{port}", timeout=1.0)
        # a bound on a hang, not a speed: the probe's own timeout is 1 s
        assert time.monotonic() - t0 < 20.0


def test_a_dask_worker_is_not_a_scheduler() -> None:
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp://",
                      host="127.0.0.1",
                      dashboard_address=None) as lc:
        probe_scheduler(lc.scheduler_address, timeout=5.0)  # the real one passes
        worker = next(iter(lc.scheduler_info["workers"]))
        with pytest.raises(NnvsicError, match="not a Dask scheduler .it says it is a Worker"):
            probe_scheduler(worker, timeout=5.0)


class _Case:
    def __init__(self, k: int) -> None:
        self.k = k

    @property
    def name(self) -> str:
        return f"c{self.k:02d}"


def _case_double(task: tuple[None, _Case]) -> dict[str, int]:
    time.sleep(0.2)
    return {"k": task[1].k, "double": 2 * task[1].k}


def test_workers_that_vanish_stop_the_run_and_keep_what_was_stored(tmp_path: Path) -> None:
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp://",
                      host="127.0.0.1",
                      dashboard_address=None) as lc:
        store = CaseStore(tmp_path, "sweep", {"x": 1})
        cases = [_Case(k) for k in range(6)]
        kept: list[str] = []

        class _Once(Executor):
            def run(self, tasks, fn, *, on_result, progress=None):  # type: ignore[no-untyped-def]
                def first_then_gone(task, result):  # type: ignore[no-untyped-def]
                    on_result(task, result)
                    kept.append(task[1].name)
                    if len(kept) == 1:
                        lc.scale(0)  # every worker leaves after the first result
                super().run(tasks, fn, on_result=first_then_gone, progress=progress)

        t0 = time.monotonic()
        with _Once(scheduler=lc.scheduler_address, no_worker_timeout=1.0) as ex, \
                pytest.raises(ClusterError, match="no live Dask worker for 1 s") as info:
            run_stored(ex, store, None, cases, _case_double, resume=False, progress=False)
        assert time.monotonic() - t0 < 60.0  # a bound on a hang
    doc = json.loads((tmp_path / "cases" / "_run.json").read_text())
    assert doc["state"] == "failed" and doc["error"] == str(info.value)
    assert kept and all(store.get(n) is not None for n in kept)
    assert f"{len(kept)} of 6 cases" in str(info.value)


def test_a_sweep_on_a_scheduler_without_workers_exits_1_and_says_so(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from distributed import LocalCluster

    out = tmp_path / "s"
    with LocalCluster(n_workers=0, processes=False, protocol="tcp://",
                      host="127.0.0.1",
                      dashboard_address=None) as lc:
        try:  # a subprocess: a hang is a failure, not a stuck test run
            r = subprocess.run([*NNVSIC, "sweep", "--out", str(out), "--methods", "cic",
                                "--stiffness", "500:500:1", "--width-error", "0:0:1",
                                "--duration", "0.5", "--quiet", "--backend", "python",
                                "--scheduler", lc.scheduler_address, "--worker-timeout", "1"],
                               env=_env(), capture_output=True, text=True, timeout=90)
        except subprocess.TimeoutExpired:
            pytest.fail("a scheduler without workers: no exit within 90 s")
    err = r.stderr.splitlines()
    assert r.returncode == 1, r.stderr
    assert len(err) == 1 and "no live Dask worker for 1 s; 0 of 1 cases" in err[0], err
    doc = json.loads((out / "cases" / "_run.json").read_text())
    assert doc["state"] == "failed" and "no live Dask worker" in doc["error"]
    # the stored run is kept: without --resume the next run refuses to throw it away
    rc = main(["sweep", "--out", str(out), "--methods", "cic", "--stiffness", "500:500:1",
               "--width-error", "0:0:1", "--duration", "0.5", "--quiet", "--backend",
               "python", "--jobs", "1"])
    assert rc == 2 and "holds an unfinished run" in capsys.readouterr().err
    rc = main(["sweep", "--out", str(out), "--methods", "cic", "--stiffness", "500:500:1",
               "--width-error", "0:0:1", "--duration", "0.5", "--quiet", "--backend",
               "python", "--jobs", "1", "--resume"])
    assert rc == 0
    assert json.loads((out / "cases" / "_run.json").read_text())["state"] == "complete"


def test_a_worker_that_joins_within_the_timeout_keeps_the_run_going(tmp_path: Path) -> None:
    from distributed import LocalCluster

    with LocalCluster(n_workers=0, threads_per_worker=1, processes=False, protocol="tcp://",
                      host="127.0.0.1", dashboard_address=None) as lc:
        store = CaseStore(tmp_path, "sweep", {"x": 1})
        joins = threading.Timer(1.0, lc.scale, args=(1,))  # 1 s without, then one worker
        joins.start()
        with Executor(scheduler=lc.scheduler_address, no_worker_timeout=10.0) as ex:
            got = run_stored(ex, store, None, [_Case(k) for k in range(3)], _case_double,
                             resume=False, progress=False)
        joins.join()
    results, ran = got
    assert ran == 3 and [r["double"] for r, _ in results] == [0, 2, 4]
    assert json.loads((tmp_path / "cases" / "_run.json").read_text())["state"] == "running"


def test_worker_timeout_must_be_positive(capsys: pytest.CaptureFixture[str],
                                         tmp_path: Path) -> None:
    rc = main(["sweep", "--out", str(tmp_path / "s"), "--worker-timeout", "0"])
    assert rc == 2 and "--worker-timeout" in capsys.readouterr().err
