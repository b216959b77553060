"""The resumable store of an experiment's cases: one JSON record per case, written whole.

:class:`CaseStore` keeps one result per case in ``DIR/cases/<case>.json`` (plus an optional
``.npy`` array), each written to a temporary file and renamed, with the run's settings in
``DIR/cases/_run.json``; ``--resume`` reruns only the cases that are missing or invalid.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from modelgen.errors import NnvsicError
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
    ``running``, ``interrupted`` or ``complete``. Each finished case is
    ``DIR/cases/<name>.json`` (``{"format", "case", "record"}``) and, when the case has an
    array, ``DIR/cases/<name>.npy``.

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

    def set_state(self, state: str) -> None:
        """Record the run's state (``running``, ``interrupted``, ``complete``)."""
        doc = {"format": STORE_FORMAT, "kind": self.kind, "settings": self.settings,
               "state": state}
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
