"""Writing files whole, for every command: output-folder checks, a lock, staged writes.

- :func:`check_out` refuses, with one line, an ``--out`` that is a file, lies below a file,
  cannot be written, or holds a folder where an output file goes.
- :class:`OutputLock` takes ``DIR/.nnvsic.lock`` (an ``flock`` on a file that holds the
  owner's pid): a second run into the same folder is refused while the first runs. A lock
  file left by a run that was killed holds no ``flock`` any more: it is stale and taken over.
- :class:`Staging` writes the final files into ``DIR/.staging-<pid>/`` and moves each into
  place with ``os.replace`` (SIGINT held off meanwhile), so a file is either the old one, or
  the new one whole; an interrupted run removes its staging folder.
- :func:`atomic_write_text`, :func:`file_mode` and :func:`sigint_held` are what ``generate``,
  ``export``, ``rest-pose`` and the experiments write with.

The experiments' resumable case store is :mod:`modelgen.experiments.store`.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import shutil
import signal
import socket
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from modelgen.errors import NnvsicError

LOCK_NAME = ".nnvsic.lock"
"""The lock file inside an output folder."""


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and not p.is_symlink():
        if p.parent == p:
            break
        p = p.parent
    return p


def check_out(out: Path, outputs: Iterable[str] = ()) -> None:
    """Refuse an output folder that cannot take the outputs; create nothing.

    Parameters
    ----------
    out
        The ``--out`` folder (it may not exist yet).
    outputs
        Names of the files that the command writes directly into ``out``.

    Raises
    ------
    NnvsicError
        When ``out`` is a file or a dangling symbolic link, lies below a file, cannot be
        written (read-only), or holds a folder named like one of ``outputs``.
    """
    if out.is_symlink() and not out.exists():
        raise NnvsicError(f"--out {out} is a symbolic link to {os.readlink(out)}, which does "
                          "not exist")
    if out.exists() and not out.is_dir():
        raise NnvsicError(f"--out {out} is a file, not a folder")
    base = _nearest_existing(out)
    if base != out and not base.is_dir():
        raise NnvsicError(f"--out {out} lies below the file {base}")
    if not os.access(base, os.W_OK | os.X_OK):
        raise NnvsicError(f"--out {out}: {base} is read-only")
    for name in outputs:
        target = out / name
        if target.is_dir():
            raise NnvsicError(f"--out {out} holds a folder {name} where an output file goes")


def _write_probe(folder: Path) -> None:
    """Create and remove a file in ``folder`` (finds read-only file systems as root)."""
    try:
        fd, name = tempfile.mkstemp(prefix=".nnvsic-probe-", dir=folder)
    except OSError as exc:
        raise NnvsicError(f"--out {folder} cannot be written: {exc.strerror}") from exc
    os.close(fd)
    os.unlink(name)


class OutputLock:
    """``DIR/.nnvsic.lock``: at most one nnvsic run writes into an output folder.

    The folder (and missing parents) is created on entry; when the run fails, what the lock
    created is removed again if it is still empty, so a refused run leaves nothing behind.

    Parameters
    ----------
    out
        The output folder.
    command
        What runs (written into the lock file with the pid and host).

    Raises
    ------
    NnvsicError
        On entry, when another live process holds the lock, or the folder cannot be made.
    """

    def __init__(self, out: Path, command: str) -> None:
        self.out = out
        self.command = command
        self.path = out / LOCK_NAME
        self._fd: int | None = None
        self._created: list[Path] = []

    def _make_dirs(self) -> None:
        missing: list[Path] = []
        p = self.out
        while not p.exists():
            missing.append(p)
            p = p.parent
        for d in reversed(missing):
            try:
                d.mkdir()
            except FileExistsError:
                continue
            except OSError as exc:
                self._remove_created()
                raise NnvsicError(f"--out {self.out} cannot be created: {exc.strerror}"
                                  ) from exc
            self._created.append(d)

    def _remove_created(self) -> None:
        for d in reversed(self._created):
            with contextlib.suppress(OSError):
                d.rmdir()
        self._created = []

    def acquire(self) -> None:
        """Take the lock (see the class docstring)."""
        self._make_dirs()
        try:
            _write_probe(self.out)
            while True:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except OSError as exc:
                    os.close(fd)
                    if exc.errno not in (errno.EAGAIN, errno.EACCES):
                        raise
                    owner = self._owner()
                    raise NnvsicError(f"--out {self.out} is in use by another nnvsic run "
                                      f"({owner}); wait for it to end or choose another "
                                      "--out") from None
                # the file may have been removed by its last owner between open and flock
                try:
                    same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
                except FileNotFoundError:
                    same = False
                if same:
                    break
                os.close(fd)
            os.ftruncate(fd, 0)
            os.write(fd, f"pid {os.getpid()} host {socket.gethostname()} {self.command}\n"
                     .encode())
            self._fd = fd
        except BaseException:
            self._remove_created()
            raise

    def _owner(self) -> str:
        try:
            text = self.path.read_text().split()
        except OSError:
            return "owner unknown"
        if len(text) >= 2 and text[0] == "pid":
            return f"pid {text[1]}"
        return "owner unknown"

    def release(self, failed: bool = False) -> None:
        """Give the lock up and remove its file; after a failure, remove empty new folders."""
        if self._fd is None:
            return
        with contextlib.suppress(OSError):
            os.unlink(self.path)
        os.close(self._fd)
        self._fd = None
        if failed:
            self._remove_created()

    def __enter__(self) -> OutputLock:
        self.acquire()
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        self.release(failed=exc_type is not None)


@contextlib.contextmanager
def sigint_held() -> Iterator[None]:
    """Hold SIGINT off in the main thread: one that arrives meanwhile is acted on at the end.

    The Python handler is swapped for one that only notes the signal. (Blocking SIGINT in
    the main thread's signal mask is not enough: the kernel then hands it to another thread,
    such as one of OpenBLAS's, and Python's handler still runs in the main thread.)
    """
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    noted: list[int] = []

    def note(signum: int, frame: Any) -> None:
        noted.append(signum)

    old = signal.signal(signal.SIGINT, note)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
        if noted and callable(old):
            old(signal.SIGINT, None)  # the default handler raises KeyboardInterrupt here


class Staging:
    """A temporary folder ``DIR/.staging-<pid>`` whose entries :meth:`commit` moves into DIR.

    Use it as a context manager: on an exception (SIGINT included) the staging folder is
    removed and DIR keeps what it held; stale staging folders of killed runs are removed on
    entry (call it under the :class:`OutputLock`).
    """

    def __init__(self, out: Path) -> None:
        self.out = out
        self.path = out / f".staging-{os.getpid()}"

    def __enter__(self) -> Staging:
        for old in self.out.glob(".staging-*"):
            shutil.rmtree(old, ignore_errors=True)
        self.path.mkdir()
        return self

    def commit(self, last: Iterable[str] = ()) -> list[Path]:
        """Move every entry of the staging folder into DIR (``last`` ones at the end).

        A folder replaces the old folder of its name as a whole. SIGINT is held off during
        the moves.

        Returns
        -------
        list of Path
            The entries now in DIR.

        Raises
        ------
        NnvsicError
            Before anything moves, when DIR holds a folder where a file goes or a file where
            a folder goes.
        """
        names = sorted(p.name for p in self.path.iterdir())
        for name in names:
            src, dst = self.path / name, self.out / name
            if dst.exists() and src.is_dir() != dst.is_dir():
                kind = "folder" if dst.is_dir() else "file"
                raise NnvsicError(f"--out {self.out} holds a {kind} {name} where an output "
                                  f"{'file' if kind == 'folder' else 'folder'} goes")
        tail = [n for n in last if n in names]
        order = [n for n in names if n not in tail] + tail
        moved: list[Path] = []
        with sigint_held():
            trash = self.path / ".old"
            trash.mkdir()
            for name in order:
                src, dst = self.path / name, self.out / name
                if src.is_dir() and dst.is_dir():
                    os.replace(dst, trash / name)
                os.replace(src, dst)
                moved.append(dst)
        return moved

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        shutil.rmtree(self.path, ignore_errors=True)


def file_mode() -> int:
    """The mode of a new file under this process's umask (``mkstemp`` makes 0600 files)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder and a rename."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, file_mode())
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
