"""Build step of the wheel: copy the top-level ``templates/``, ``runtime/`` and the guide in.

The repository keeps ``templates/``, ``runtime/`` and ``docs/`` at its top level. A wheel
needs them inside the package, so the build copies them to ``modelgen/_bundled/`` (the
runtime's own tests stay out; of ``docs/`` only its pages, ``*.md``). ``modelgen.resources.
resource`` finds them there in an installed wheel, and at the top level in a checkout; an
editable install (``make venv``) copies nothing.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
BUNDLED = ("templates", "runtime", "docs")
"""The folders copied; the same list as ``modelgen.resources.BUNDLED`` (a test checks it)."""
IGNORED = shutil.ignore_patterns("tests", "__pycache__", "*.o", "*.a", "*.so")


class BuildPyWithResources(build_py):
    """``build_py`` that also copies :data:`BUNDLED` into ``modelgen/_bundled/``."""

    def run(self) -> None:
        """Build the Python modules, then copy the resource folders next to them."""
        super().run()
        if getattr(self, "editable_mode", False):
            return
        target = Path(self.build_lib) / "modelgen" / "_bundled"
        if target.exists():
            shutil.rmtree(target)
        for name in BUNDLED:
            if name == "docs":  # the guide's pages, not its figures or results
                (target / name).mkdir(parents=True)
                for page in sorted((ROOT / name).glob("*.md")):
                    shutil.copy2(page, target / name / page.name)
                continue
            shutil.copytree(ROOT / name, target / name, ignore=IGNORED)


setup(cmdclass={"build_py": BuildPyWithResources})
