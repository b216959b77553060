"""Where the cases of a campaign or a sweep run: in this process, or on Dask distributed.

:class:`Executor` (or :func:`run_tasks`) runs ``fn(task)`` for every task and hands each
result to ``on_result`` in this process as soon as it arrives (the caller stores it at once,
so an interrupted run keeps what finished):

- ``jobs == 1`` and no scheduler: one after the other, in this process;
- ``scheduler="ADDRESS"``: on an existing Dask cluster (``tcp://host:8786``), through a
  :class:`distributed.Client`; the workers need ``modelgen`` installed and the config file
  at the same path;
- otherwise a local Dask cluster of ``jobs`` worker processes (one thread each, no
  dashboard, on 127.0.0.1) that lives as long as the call.

SIGINT (KeyboardInterrupt) cancels what is queued and, for a local cluster, kills its worker
processes at once (they ignore SIGINT themselves, so that a Ctrl-C in a terminal reaches only
this process), then closes the cluster: the call returns within about a second. On an
existing cluster the queued tasks are cancelled; a task that is already running finishes on
its worker, and its result is dropped.

Each worker process builds the controller of a (backend, method, config) once and reuses it
for every later case (:func:`controller_for`). :class:`Progress` draws the bar on stderr.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import numpy.typing as npt

from modelgen.errors import NnvsicError

__all__ = ["Executor", "Progress", "controller_for", "run_tasks", "worker_info"]

Array = npt.NDArray[np.float64]

_CACHE: dict[tuple[str, str, str, int], tuple[Any, Array]] = {}
BUILDS: list[tuple[str, str, str]] = []
"""Every controller this process built (backend, method, config): for tests and reports."""


def controller_for(backend: str, method: str, config: str | Path | None) -> tuple[Any, bool]:
    """The controller of this process (and thread) for ``(backend, method, config)``.

    The first call builds it (:func:`modelgen.sim.loop.make_controller`: loads the compiled
    library or the reference); later calls return the same object with its ``params`` put
    back to what they were when it was built, so no case sees the params of the one before.

    Returns
    -------
    (controller, reused)
        ``reused`` is False when this call built it.
    """
    from modelgen.sim.loop import make_controller

    key = (backend, method, str(config or ""), threading.get_ident())
    hit = _CACHE.get(key)
    if hit is not None:
        ctrl, params0 = hit
        ctrl.params = params0.copy()
        return ctrl, True
    ctrl = make_controller(backend, method, config)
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

    Raises
    ------
    NnvsicError
        ``jobs < 1``, or the scheduler cannot be reached.
    """

    def __init__(self, jobs: int = 1, scheduler: str | None = None) -> None:
        if jobs < 1:
            raise NnvsicError(f"--jobs must be >= 1, got {jobs}")
        self.jobs = jobs
        self.scheduler = scheduler
        self._cluster: Any = None
        self._client: Any = None

    def __enter__(self) -> Executor:
        if self.scheduler is not None:
            from distributed import Client

            _quiet_dask()
            try:
                self._client = Client(self.scheduler, timeout=10)
            except (OSError, TimeoutError, ValueError) as exc:
                raise NnvsicError(f"--scheduler {self.scheduler}: cannot reach the Dask "
                                  f"scheduler ({exc})") from None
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
        futures = {client.submit(fn, task, pure=False, key=f"nnvsic-case-{k}"): task
                   for k, task in enumerate(tasks)}
        try:
            for fut in as_completed(futures):
                result = fut.result()
                on_result(futures[fut], result)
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
