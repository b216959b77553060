"""Where the package finds its templates and C runtime sources, and where it builds libraries.

Two layouts are supported, and every user of a shipped file goes through :func:`resource`:

- a **source checkout** (``make venv``, an editable install): ``templates/`` and ``runtime/`` sit
  at the top of the repository, next to ``modelgen/``;
- an **installed wheel**: the build step of ``setup.py`` copied them into the package, under
  ``modelgen/_bundled/``.

Built libraries never go into the package folder (site-packages): see :func:`cache_dir`.
"""

from __future__ import annotations

import os
from pathlib import Path

from modelgen.errors import NnvsicError

PACKAGE_DIR = Path(__file__).resolve().parent
"""The folder of the ``modelgen`` package."""

BUNDLE_DIR = PACKAGE_DIR / "_bundled"
"""Copies of the top-level resource folders, present only in an installed wheel."""

BUNDLED = ("templates", "runtime", "docs")
"""Top-level folders of the repository that the wheel carries (setup.py copies these; of
``docs/`` only the guide's pages, ``docs/*.md``, not the figures or the results)."""

_CHECKOUT_MARKERS = ("pyproject.toml", "runtime/include/nnvsic.h", "templates")


def checkout_root() -> Path | None:
    """The source checkout the package runs from, or None when it runs from a wheel.

    The package runs from a checkout when it has no bundle and its parent folder holds the
    repository's ``pyproject.toml``, ``runtime/`` and ``templates/``.
    """
    if BUNDLE_DIR.is_dir():
        return None
    root = PACKAGE_DIR.parent
    if all((root / m).exists() for m in _CHECKOUT_MARKERS):
        return root
    return None


def resource(*parts: str) -> Path:
    """Path of a shipped resource, e.g. ``resource("templates")``, ``resource("runtime", "src")``.

    Parameters
    ----------
    parts
        Path below the repository's top level; the first part must be one of :data:`BUNDLED`.

    Raises
    ------
    NnvsicError
        When the package is neither a checkout nor a complete wheel (a broken install).
    """
    if not parts or parts[0] not in BUNDLED:
        raise ValueError(f"not a shipped resource: {'/'.join(parts)} (one of {BUNDLED})")
    root = checkout_root()
    base = root if root is not None else BUNDLE_DIR
    path = base.joinpath(*parts)
    if not path.exists():
        raise NnvsicError(f"{path} is missing: the modelgen installation is incomplete "
                          "(reinstall it from a wheel built by `pip wheel .`)")
    return path


def checkout_path(*parts: str, what: str) -> Path:
    """Path of a file that only a source checkout has (``bench/``, ``generated/``, ``build/``).

    Raises
    ------
    NnvsicError
        When the package runs from a wheel; ``what`` names the action that needs the checkout.
    """
    root = checkout_root()
    if root is None:
        raise NnvsicError(f"{what} needs a source checkout of nnvsic (this is an installed "
                          "package)")
    return root.joinpath(*parts)


def cache_dir() -> Path:
    """Folder for libraries built on demand (``Controller.from_config`` of any scene).

    ``$NNVSIC_CACHE_DIR`` when set; else ``build/`` of the source checkout; else
    ``$XDG_CACHE_HOME/nnvsic`` (default ``~/.cache/nnvsic``). Never inside site-packages.
    """
    env = os.environ.get("NNVSIC_CACHE_DIR")
    if env:
        return Path(env)
    root = checkout_root()
    if root is not None:
        return root / "build"
    xdg = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(xdg) / "nnvsic"


def default_library() -> Path | None:
    """``build/libnnvsic.so`` of the checkout (``make build``); None when installed."""
    root = checkout_root()
    return None if root is None else root / "build" / "libnnvsic.so"
