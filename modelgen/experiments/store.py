"""The resumable store of an experiment's cases: one JSON record per case, written whole.

:class:`CaseStore` keeps one result per case in ``DIR/cases/<case>.json`` (plus an optional
``.npy`` array), each written to a temporary file and renamed, with the run's settings in
``DIR/cases/_run.json``; ``--resume`` reruns only the cases that are missing or invalid.
:func:`run_stored` is the loop a campaign and a sweep share: run what the store lacks on an
:class:`~modelgen.experiments.execute.Executor`, store each result as it arrives, mark an
interrupted run, and read every case back in order.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from modelgen.errors import NnvsicError
from modelgen.experiments.execute import Executor, Progress
from modelgen.files import atomic_write_text

STORE_FORMAT = 1
"""Version of the case files; a file of another version is invalid (rerun on resume)."""


def _atomic_save_npy(path: Path, array: npt.NDArray[np.float64]) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.save(fh, array, allow_pickle=False)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


class CaseStore:
    """Per-case results of one run in ``DIR/cases/``, and the run's settings.

    ``DIR/cases/_run.json`` holds ``{"format", "kind", "settings", "state"}`` with state
    ``running``, ``interrupted`` (SIGINT), ``failed`` (the run stopped on an error, such as
    a scheduler without live workers; ``"error"`` holds its line) or ``complete``. Each
    finished case is ``DIR/cases/<name>.json`` (``{"format", "case", "record"}``) and, when
    the case has an array, ``DIR/cases/<name>.npy``.

    Parameters
    ----------
    out
        The output folder.
    kind
        ``campaign`` or ``sweep``.
    settings
        Everything that decides the results (JSON-ready); a resume must match it exactly.
    """

    RUN = "_run.json"

    def __init__(self, out: Path, kind: str, settings: Mapping[str, Any]) -> None:
        self.folder = out / "cases"
        self.kind = kind
        self.settings = json.loads(json.dumps(dict(settings)))

    def _run_doc(self) -> dict[str, Any] | None:
        try:
            doc = json.loads((self.folder / self.RUN).read_text())
        except (OSError, ValueError):
            return None
        return doc if isinstance(doc, dict) else None

    def open(self, resume: bool) -> None:
        """Start the store: a fresh run, or a resume of the run found in the folder.

        Raises
        ------
        NnvsicError
            Without ``resume``, when the folder holds an unfinished run (its results would be
            thrown away); with ``resume``, when the stored run has other settings.
        """
        doc = self._run_doc()
        exists = self.folder.is_dir() and any(self.folder.iterdir())
        if resume and doc is not None:
            if doc.get("kind") != self.kind:
                raise NnvsicError(f"--resume: {self.folder.parent} holds a {doc.get('kind')} "
                                  f"run, not a {self.kind}")
            old = doc.get("settings", {})
            if old != self.settings:
                diff = sorted(k for k in set(old) | set(self.settings)
                              if old.get(k) != self.settings.get(k))
                k = diff[0] if diff else "?"
                raise NnvsicError(
                    f"--resume: {self.folder.parent} was started with other settings "
                    f"({k}: {json.dumps(old.get(k))} there, {json.dumps(self.settings.get(k))} "
                    "now); use the same flags or another --out")
        elif exists and not resume:
            if doc is None or doc.get("state") != "complete":
                n = len(list(self.folder.glob("*.json"))) - (1 if doc is not None else 0)
                raise NnvsicError(f"--out {self.folder.parent} holds an unfinished run "
                                  f"({max(n, 0)} case results in cases/): add --resume to "
                                  "finish it, or choose another --out")
            shutil.rmtree(self.folder)
        elif exists and resume:  # a cases/ folder without a readable _run.json
            raise NnvsicError(f"--resume: {self.folder} holds no readable {self.RUN}; "
                              "choose another --out")
        self.folder.mkdir(exist_ok=True)
        self.set_state("running")

    def set_state(self, state: str, error: str | None = None) -> None:
        """Record the run's state (``running``, ``interrupted``, ``failed``, ``complete``).

        ``error``: the one line that stopped a ``failed`` run (kept in ``"error"``).
        """
        doc: dict[str, Any] = {"format": STORE_FORMAT, "kind": self.kind,
                               "settings": self.settings, "state": state}
        if error is not None:
            doc["error"] = error
        atomic_write_text(self.folder / self.RUN, json.dumps(doc, indent=1) + "\n")

    def put(self, name: str, record: Mapping[str, Any],
            array: npt.NDArray[np.float64] | None = None) -> None:
        """Store the result of case ``name`` (the array first, then the JSON that names it)."""
        if array is not None:
            _atomic_save_npy(self.folder / f"{name}.npy", np.asarray(array, dtype=np.float64))
        doc = {"format": STORE_FORMAT, "case": name, "has_array": array is not None,
               "record": record}
        atomic_write_text(self.folder / f"{name}.json", json.dumps(doc) + "\n")

    def get(self, name: str) -> tuple[dict[str, Any], npt.NDArray[np.float64] | None] | None:
        """The stored result of case ``name``, or None when it is missing or invalid.

        Invalid: unreadable or truncated JSON, another format, another case name, or a
        missing or unreadable array.
        """
        try:
            doc = json.loads((self.folder / f"{name}.json").read_text())
        except (OSError, ValueError):
            return None
        if (not isinstance(doc, dict) or doc.get("format") != STORE_FORMAT
                or doc.get("case") != name or not isinstance(doc.get("record"), dict)):
            return None
        array = None
        if doc.get("has_array"):
            try:
                array = np.load(self.folder / f"{name}.npy", allow_pickle=False)
            except (OSError, ValueError):
                return None
        return doc["record"], array

    def drop_arrays(self) -> None:
        """Remove the ``.npy`` arrays once the final files that needed them are written.

        Their cases then read as invalid: a later ``--resume`` reruns them.
        """
        for p in self.folder.glob("*.npy"):
            p.unlink()


class _Named(Protocol):
    @property
    def name(self) -> str: ...


Stored = tuple[dict[str, Any], npt.NDArray[np.float64] | None]
"""A case's stored result: its JSON record and its array (None: the case has none)."""


def run_stored(executor: Executor, store: CaseStore, settings: Any, cases: Sequence[_Named],
               fn: Callable[[Any], Any], *, resume: bool, progress: bool,
               with_array: bool = False) -> tuple[list[Stored], int]:
    """Run ``fn((settings, case))`` for every case ``store`` lacks; return all cases' results.

    Opens ``store`` (a fresh run or, with ``resume``, the run found in its folder), runs the
    missing cases on ``executor`` with a progress bar on stderr (``progress``), and stores each
    result under ``case.name`` as it arrives; ``fn`` returns a record, or with ``with_array``
    a ``(record, array)`` pair.

    Returns
    -------
    (results, ran)
        Every case's stored result, in the order of ``cases``; how many ran now.

    Raises
    ------
    NnvsicError
        From :meth:`CaseStore.open` (a resume with other settings, an unfinished run).
        Also when a case or the cluster fails mid-run (``ClusterError``: no live worker),
        after the store's state is set to ``failed`` with that line (the finished cases stay).
    KeyboardInterrupt
        On SIGINT, after the store's state is set to ``interrupted`` (the finished cases stay).
    """
    store.open(resume)
    todo = [c for c in cases if store.get(c.name) is None]
    bar = Progress(len(cases), len(cases) - len(todo), enabled=progress)

    def keep(task: tuple[Any, _Named], result: Any) -> None:
        record, array = result if with_array else (result, None)
        store.put(task[1].name, record, array)

    bar.start()
    try:
        executor.run([(settings, c) for c in todo], fn, on_result=keep, progress=bar)
    except NnvsicError as exc:
        bar.close()
        store.set_state("failed", str(exc))
        raise
    except BaseException:
        bar.close()
        store.set_state("interrupted")
        raise
    bar.close()
    results = []
    for c in cases:
        got = store.get(c.name)
        if got is None:  # pragma: no cover - every case was just stored
            raise NnvsicError(f"case {c.name} has no valid result in {store.folder}")
        results.append(got)
    return results, len(todo)
