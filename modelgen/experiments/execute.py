"""Where the cases of a campaign or a sweep run: in this process, or on Dask distributed.

:class:`Executor` (or :func:`run_tasks`) runs ``fn(task)`` for every task and hands each
result to ``on_result`` in this process as soon as it arrives (the caller stores it at once,
so an interrupted run keeps what finished):

- ``jobs == 1`` and no scheduler: one after the other, in this process;
- ``scheduler="ADDRESS"``: on an existing Dask cluster (``tcp://host:8786``), through a
  :class:`distributed.Client`; the workers need ``modelgen`` installed, nothing else: every
  file a case reads (the scene config, its URDFs, a path file, an object file) is read here,
  before any task is sent, and its content travels with the task (:class:`SceneFiles`), so
  neither the worker's folder nor its files matter;
- otherwise a local Dask cluster of ``jobs`` worker processes (one thread each, no
  dashboard, on 127.0.0.1) that lives as long as the call.

SIGINT (KeyboardInterrupt) cancels what is queued and, for a local cluster, kills its worker
processes at once (they ignore SIGINT themselves, so that a Ctrl-C in a terminal reaches only
this process), then closes the cluster: the call returns within about a second. On an
existing cluster the queued tasks are cancelled; a task that is already running finishes on
its worker, and its result is dropped.

Every task is submitted under a key that holds the run's own id (``nnvsic-<run id>-<k>``,
a fresh random id per :meth:`Executor.run`): two runs on one scheduler never share a key, so
neither can receive the other's results (Dask hands a task with a known key the result it
already has).

Each worker process builds the controller of a (backend, method, scene) once and reuses it
for every later case (:func:`controller_for`). :class:`Progress` draws the bar on stderr.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import signal
import sys
import tempfile
import threading
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import numpy.typing as npt

from modelgen.errors import NnvsicError

__all__ = ["Executor", "Progress", "SceneFiles", "controller_for", "run_tasks", "worker_info"]

Array = npt.NDArray[np.float64]

@dataclass(frozen=True)
class SceneFiles:
    """A scene config and both its URDFs, read where the command runs: what a task carries.

    A worker never opens the config path: :meth:`scene` parses :attr:`text` and uses the
    URDF bytes carried here (the client's file when the worker sees the same bytes at the
    same absolute path, so that meshes beside it resolve; else a copy in the cache,
    ``<cache>/task-files/<sha256>/NAME``).

    Attributes
    ----------
    path : str
        The config's absolute path where the command runs (names it; anchors nothing).
    text : str
        The config file's content (UTF-8).
    urdfs : tuple of 2 (str, bytes)
        Arm 1's and arm 2's URDF: absolute path where the command runs, and content.
    digest : str
        :attr:`modelgen.config.SceneConfig.digest` of these files (hex).
    """

    path: str
    text: str
    urdfs: tuple[tuple[str, bytes], tuple[str, bytes]]
    digest: str

    @classmethod
    def read(cls, config: str | Path | None) -> SceneFiles:
        """Read ``config`` (None: the default scene) and its URDFs here, and check them.

        Raises
        ------
        NnvsicError
            (a ``ConfigError``) for a missing, unreadable or invalid config or URDF.
        """
        from modelgen.config import load_config

        cfg = load_config(config)
        text = cfg.path.read_text(encoding="utf-8")
        u1, u2 = (str(p.resolve()) for p in cfg.urdf_paths)
        files = cls(path=str(cfg.path.resolve()), text=text,
                    urdfs=((u1, Path(u1).read_bytes()), (u2, Path(u2).read_bytes())),
                    digest=cfg.digest)
        if files.scene_digest() != cfg.digest:  # a file changed between the two reads
            raise NnvsicError(f"{cfg.path.name}: the config or a URDF changed while read")
        return files

    def scene_digest(self) -> str:
        """The digest of the carried content (as :func:`modelgen.config.parse_config`)."""
        h = hashlib.sha256(self.text.encode())
        for _, data in self.urdfs:
            h.update(data)
        return h.hexdigest()

    def _urdf_here(self, where: str, data: bytes) -> Path:
        p = Path(where)
        with contextlib.suppress(OSError):
            if p.is_file() and p.read_bytes() == data:
                return p
        from modelgen.resources import cache_dir

        folder = cache_dir() / "task-files" / hashlib.sha256(data).hexdigest()[:32]
        target = folder / p.name
        if not (target.is_file() and target.read_bytes() == data):
            folder.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", dir=folder)
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            os.replace(tmp, target)
        return target

    def scene(self) -> Any:
        """The :class:`modelgen.config.SceneConfig` of the carried files (on a worker)."""
        from modelgen.config import parse_config

        urdfs = (self._urdf_here(*self.urdfs[0]), self._urdf_here(*self.urdfs[1]))
        cfg = parse_config(self.text, Path(self.path), urdfs=urdfs)
        if cfg.digest != self.digest:  # pragma: no cover - the bytes are the ones hashed
            raise NnvsicError(f"{Path(self.path).name}: the carried files do not match")
        return cfg


_CACHE: dict[tuple[str, str, str, int], tuple[Any, Array]] = {}
BUILDS: list[tuple[str, str, str]] = []
"""Every controller this process built (backend, method, scene): for tests and reports."""


def _build(backend: str, method: str, config: str | Path | SceneFiles | None) -> Any:
    from modelgen.sim.loop import make_controller

    if not isinstance(config, SceneFiles):
        return make_controller(backend, method, config)
    from modelgen.cycle_layout import METHODS
    from modelgen.robots import build_scene

    if method not in METHODS:
        raise NnvsicError(f"unknown method '{method}' (known: {', '.join(METHODS)})")
    cfg = config.scene()
    if backend == "c":
        from modelgen.binding import Controller

        return Controller(cfg, build_scene(cfg), method)
    if backend == "python":
        from modelgen.reference.controller import ReferenceController

        return ReferenceController(cfg, build_scene(cfg), method)
    raise NnvsicError(f"unknown backend '{backend}' (known: c, python)")


def controller_for(backend: str, method: str,
                   config: str | Path | SceneFiles | None) -> tuple[Any, bool]:
    """The controller of this process (and thread) for ``(backend, method, config)``.

    The first call builds it (:func:`modelgen.sim.loop.make_controller` for a path or None;
    the carried content of a :class:`SceneFiles`; loads the compiled library or the
    reference); later calls return the same object with its ``params`` put back to what they
    were when it was built, so no case sees the params of the one before. A
    :class:`SceneFiles` is keyed by its digest: two scenes of one path never share one.

    Returns
    -------
    (controller, reused)
        ``reused`` is False when this call built it.
    """
    scene = (f"{config.path}@{config.digest}" if isinstance(config, SceneFiles)
             else str(config or ""))
    key = (backend, method, scene, threading.get_ident())
    hit = _CACHE.get(key)
    if hit is not None:
        ctrl, params0 = hit
        ctrl.params = params0.copy()
        return ctrl, True
    ctrl = _build(backend, method, config)
    _CACHE[key] = (ctrl, np.array(ctrl.params, dtype=float))
    BUILDS.append(key[:3])
    return ctrl, False


def worker_info(reused: bool, cpu_s: float) -> dict[str, Any]:
    """Where and at what cost a case ran: ``{"pid", "host", "controller_reused", "cpu_s"}``.

    ``cpu_s`` is the CPU time of the case's process (s): unlike the wall time it barely
    depends on what else the machine runs, so it measures the cost of a sweep.
    """
    import socket

    return {"pid": os.getpid(), "host": socket.gethostname(), "controller_reused": reused,
            "cpu_s": cpu_s}


def _duration(seconds: float) -> str:
    s = max(0, int(round(seconds)))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {(s % 3600) // 60:02d} min"


class Progress:
    """Cases done and time left, on stderr.

    On a terminal: one bar redrawn in place. Elsewhere (a pipe, a log file): one line every
    ``every`` cases and at the end. Off entirely with ``enabled=False`` (``--quiet``).

    Parameters
    ----------
    total
        Number of cases of the run.
    done
        Cases already done (resumed); they do not count for the time left.
    enabled
        Draw anything at all.
    stream
        Where to draw (default: ``sys.stderr``).
    every
        Cases between two lines when not on a terminal (default: a tenth of the run).
    """

    def __init__(self, total: int, done: int = 0, *, enabled: bool = True,
                 stream: TextIO | None = None, every: int | None = None) -> None:
        self.total = total
        self.done = done
        self.start_done = done
        self.enabled = enabled and total > 0
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.every = every if every is not None else max(1, (total - done) // 10)
        self.t0 = time.perf_counter()
        self._open = False

    def left_s(self) -> float | None:
        """Estimated time left (s): the mean wall time per case of this run times the rest."""
        ran = self.done - self.start_done
        if ran <= 0:
            return None
        return (time.perf_counter() - self.t0) / ran * (self.total - self.done)

    def text(self) -> str:
        """The status line: ``12/392 cases, 3 min 10 s elapsed, about 9 min 40 s left``."""
        el = time.perf_counter() - self.t0
        left = self.left_s()
        tail = "" if left is None or self.done >= self.total else \
            f", about {_duration(left)} left"
        return f"{self.done}/{self.total} cases, {_duration(el)} elapsed{tail}"

    def start(self) -> None:
        """Draw the state before the first case ends (and say how many were done before)."""
        if not self.enabled or self.done >= self.total:
            return
        if self.tty:
            self._draw()
        else:
            earlier = f" ({self.done} done earlier)" if self.done else ""
            self.stream.write(f"nnvsic: {self.total - self.done} cases to run{earlier}\n")
        self.stream.flush()

    def _draw(self) -> None:
        width = 28
        fill = int(width * self.done / max(self.total, 1))
        bar = "#" * fill + "-" * (width - fill)
        self.stream.write(f"\r[{bar}] {self.text():<70}")
        self._open = True

    def advance(self, n: int = 1) -> None:
        """Count ``n`` more cases done and redraw."""
        self.done += n
        if not self.enabled:
            return
        if self.tty:
            self._draw()
            if self.done >= self.total:
                self.close()
        elif (self.done - self.start_done) % self.every == 0 or self.done >= self.total:
            self.stream.write(f"nnvsic: {self.text()}\n")
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line (before anything else is printed)."""
        if self._open:
            self.stream.write("\n")
            self.stream.flush()
            self._open = False


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Ignore SIGINT while worker processes are spawned, so that they inherit SIG_IGN."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _quiet_dask() -> None:
    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL)


def _kill_local(cluster: Any) -> None:
    """Kill the worker processes of our local cluster (no restart), then close it."""
    import psutil

    _quiet_dask()
    nannies = list(getattr(cluster, "workers", {}).values())
    for nanny in nannies:
        with contextlib.suppress(Exception):
            nanny.close_gracefully()  # a nanny whose worker dies does not restart it
    for nanny in nannies:
        pid = getattr(nanny, "pid", None)
        if not pid:
            continue
        with contextlib.suppress(psutil.Error):
            proc = psutil.Process(pid)
            for child in proc.children(recursive=True):
                with contextlib.suppress(psutil.Error):
                    child.kill()
            proc.kill()
    with contextlib.suppress(Exception):
        cluster.close(timeout=2)


CONNECT_TIMEOUT_S = 10.0
"""Seconds within which ``--scheduler``'s address must answer as a Dask scheduler."""

NO_WORKER_TIMEOUT_S = 60.0
"""Seconds an existing scheduler may have no live worker, with tasks pending, before the run
stops (:class:`ClusterError`)."""


class ClusterError(NnvsicError):
    """An existing Dask cluster stopped serving the run (no live worker): exit 1."""

    exit_code = 1


def _unreachable(address: str, why: str) -> str:
    return f"--scheduler {address}: cannot reach the Dask scheduler ({one_line(why)})"


def one_line(text: str) -> str:
    """``text`` on one line (whitespace runs become one space), at most 200 characters."""
    flat = " ".join(str(text).split())
    return flat if len(flat) <= 200 else flat[:197] + "..."


def probe_scheduler(address: str, timeout: float = CONNECT_TIMEOUT_S) -> None:
    """Check within ``timeout`` seconds that a Dask scheduler answers at ``address``.

    Opens one Dask connection (the comm handshake) and asks for the server's identity; the
    answer must say ``type: Scheduler``. Anything else (a refused port, a server that sends
    a banner or waits for an HTTP request, a worker's address) is refused the same way.

    Raises
    ------
    NnvsicError
        ``--scheduler ADDRESS: cannot reach the Dask scheduler (WHY)``.
    """
    import asyncio

    from distributed.comm import connect

    async def ask() -> Any:
        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            with contextlib.suppress(Exception):
                await comm.close()

    try:
        reply = asyncio.run(asyncio.wait_for(ask(), timeout))
    except TimeoutError:
        raise NnvsicError(_unreachable(address, f"no Dask answer within {timeout:g} s")
                          ) from None
    except Exception as exc:  # noqa: BLE001 - a banner can fail in any way (MemoryError too)
        why = str(exc) or type(exc).__name__
        if not isinstance(exc, OSError):
            why = f"what answers is not a Dask scheduler: {type(exc).__name__}"
        raise NnvsicError(_unreachable(address, why)) from None
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        kind = reply.get("type") if isinstance(reply, dict) else type(reply).__name__
        raise NnvsicError(_unreachable(address, f"what answers is not a Dask scheduler "
                                                f"(it says it is a {kind})"))


class _WorkerWatch:
    """Raises :class:`ClusterError` once the scheduler has had no live worker too long."""

    def __init__(self, client: Any, address: str | None, limit: float) -> None:
        self.client = client
        self.address = address
        self.limit = limit
        self.since: float | None = None
        self.next_poll = 0.0

    def check(self, done: int, total: int) -> None:
        now = time.monotonic()
        if now < self.next_poll:
            return
        self.next_poll = now + min(1.0, self.limit / 4)
        try:
            workers = len(self.client.nthreads())
        except Exception:  # noqa: BLE001 - a scheduler that stopped answering: no worker
            workers = 0
        if workers:
            self.since = None
            return
        if self.since is None:
            self.since = now
        elif now - self.since >= self.limit:
            raise ClusterError(f"--scheduler {self.address}: no live Dask worker for "
                               f"{self.limit:g} s; {done} of {total} cases of this run were "
                               "stored (add --resume to finish)")


class Executor:
    """Runs the tasks of one campaign or sweep (see the module docstring).

    Use it as a context manager: entering connects to ``scheduler`` (so an unreachable one is
    refused before anything is written); a local cluster starts at the first :meth:`run` that
    has tasks and ends with the context.

    Parameters
    ----------
    jobs
        Local worker processes (1: run here, one after the other); not used with
        ``scheduler``.
    scheduler
        Address of an existing Dask scheduler, or None.
    connect_timeout
        Seconds within which the scheduler must answer as a Dask scheduler
        (:func:`probe_scheduler`).
    no_worker_timeout
        Seconds the scheduler may have no live worker while tasks are pending before the
        run stops with :class:`ClusterError`.

    Raises
    ------
    NnvsicError
        ``jobs < 1``, or the scheduler cannot be reached or is no Dask scheduler.
    """

    def __init__(self, jobs: int = 1, scheduler: str | None = None, *,
                 connect_timeout: float = CONNECT_TIMEOUT_S,
                 no_worker_timeout: float = NO_WORKER_TIMEOUT_S) -> None:
        if jobs < 1:
            raise NnvsicError(f"--jobs must be >= 1, got {jobs}")
        self.jobs = jobs
        self.scheduler = scheduler
        self.connect_timeout = connect_timeout
        self.no_worker_timeout = no_worker_timeout
        self.run_ids: list[str] = []
        """The id of every :meth:`run` that submitted tasks (in their keys), in order."""
        self._cluster: Any = None
        self._client: Any = None

    def __enter__(self) -> Executor:
        if self.scheduler is not None:
            from distributed import Client

            _quiet_dask()
            probe_scheduler(self.scheduler, self.connect_timeout)
            try:
                self._client = Client(self.scheduler, timeout=self.connect_timeout)
            except Exception as exc:  # noqa: BLE001 - any failure here is "cannot reach"
                raise NnvsicError(_unreachable(self.scheduler, str(exc) or type(exc).__name__)
                                  ) from None
        return self

    def _start_local(self, n_tasks: int) -> None:
        from distributed import Client, LocalCluster

        _quiet_dask()
        with _sigint_ignored():
            self._cluster = LocalCluster(
                n_workers=min(self.jobs, n_tasks), threads_per_worker=1, processes=True,
                host="127.0.0.1", dashboard_address=None, silence_logs=logging.CRITICAL,
                memory_limit=0,
                # no dashboard, and its HTTP server on a free port: no warning when 8787 is taken
                scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
        self._client = Client(self._cluster)

    def run(self, tasks: Sequence[Any], fn: Callable[[Any], Any], *,
            on_result: Callable[[Any, Any], None], progress: Progress | None = None) -> None:
        """Run ``fn(task)`` for every task; call ``on_result(task, result)`` here as each ends.

        Parameters
        ----------
        tasks
            Picklable task descriptions.
        fn
            A module-level function (the workers import it by name).
        on_result
            Called in this process, in the order the results arrive.
        progress
            Advanced once per result.

        Raises
        ------
        KeyboardInterrupt
            On SIGINT, after the queued tasks are cancelled and a local cluster's workers are
            killed.
        """
        if not tasks:
            return
        if self.scheduler is None and self.jobs == 1:
            for task in tasks:
                on_result(task, fn(task))
                if progress is not None:
                    progress.advance()
            return
        from distributed import as_completed

        if self._client is None:
            self._start_local(len(tasks))
        client = self._client
        run_id = uuid.uuid4().hex[:16]
        self.run_ids.append(run_id)
        futures = {client.submit(fn, task, pure=False, key=f"nnvsic-{run_id}-{k}"): task
                   for k, task in enumerate(tasks)}
        try:
            done = as_completed(futures)
            watch = _WorkerWatch(client, self.scheduler, self.no_worker_timeout) \
                if self.scheduler is not None else None
            stored = 0
            while not done.is_empty():
                if not done.has_ready():
                    if watch is not None:
                        watch.check(stored, len(futures))
                    time.sleep(0.02)
                    continue
                for fut in done.next_batch(block=False):
                    result = fut.result()
                    on_result(futures[fut], result)
                    stored += 1
                    if progress is not None:
                        progress.advance()
        except BaseException:
            _quiet_dask()
            with contextlib.suppress(Exception):
                client.cancel(list(futures))
            if self._cluster is not None:
                _kill_local(self._cluster)
                self._cluster = None
            raise

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if self._client is not None:
            with contextlib.suppress(Exception):
                self._client.close(timeout=2)
            self._client = None
        if self._cluster is not None:
            with contextlib.suppress(Exception):
                self._cluster.close(timeout=10)
            self._cluster = None


def run_tasks(tasks: Sequence[Any], fn: Callable[[Any], Any], *,
              on_result: Callable[[Any, Any], None], jobs: int = 1,
              scheduler: str | None = None, progress: Progress | None = None) -> None:
    """One :meth:`Executor.run` in its own :class:`Executor` (see there)."""
    with Executor(jobs, scheduler) as ex:
        ex.run(tasks, fn, on_result=on_result, progress=progress)
