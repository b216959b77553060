"""tools/ensure-system-packages: what ``make test`` installs on a fresh machine, or asks for.

The script runs on a PATH from which the Arm toolchain, QEMU, clang and llvm are missing, with
a fake apt-get that records its arguments and "installs" stand-ins; ``id`` is faked to run it
as root and as a user.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "tools" / "ensure-system-packages"
LIST = REPO / "tools" / "system-packages.txt"
PRESENT = ("bash", "dirname", "python3", "make", "cc", "gcc", "cmake", "pkg-config", "touch",
           "chmod")
"""Tools the fake PATH keeps (links to the real ones)."""

FAKE_APT = """#!/bin/sh
echo "$@" >> "{log}"
if [ "$1" = install ]; then
    for pkg in "$@"; do
        case "$pkg" in
        gcc-arm-none-eabi) printf '#!/bin/sh\\nif [ -f {bin}/newlib ]; then echo {bin}/newlib; \\
else echo rdimon.specs; fi\\n' > {bin}/arm-none-eabi-gcc; chmod +x {bin}/arm-none-eabi-gcc ;;
        libnewlib-arm-none-eabi) touch {bin}/newlib ;;
        qemu-system-arm) printf '#!/bin/sh\\n' > {bin}/qemu-system-arm
            chmod +x {bin}/qemu-system-arm ;;
        clang) printf '#!/bin/sh\\n' > {bin}/clang; chmod +x {bin}/clang ;;
        llvm) for t in llvm-profdata llvm-cov; do printf '#!/bin/sh\\n' > {bin}/$t
            chmod +x {bin}/$t; done ;;
        esac
    done
fi
"""


def _fake_path(tmp: Path, uid: int) -> tuple[dict[str, str], Path]:
    bin_dir = tmp / "bin"
    bin_dir.mkdir()
    for tool in PRESENT:  # python3: the interpreter itself (a pyenv shim needs more tools)
        real = str(Path(sys.executable).resolve()) if tool == "python3" else shutil.which(tool)
        if real is None:
            pytest.skip(f"needs {tool}")
        (bin_dir / tool).symlink_to(real)
    (bin_dir / "id").write_text(f"#!/bin/sh\necho {uid}\n")
    log = tmp / "apt.log"
    (bin_dir / "apt-get").write_text(FAKE_APT.format(log=log, bin=bin_dir))
    for f in ("id", "apt-get"):
        (bin_dir / f).chmod(0o755)
    return {"PATH": str(bin_dir), "HOME": str(tmp)}, log


def _ensure(env: dict[str, str], *groups: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([shutil.which("bash") or "bash", str(SCRIPT), *groups], env=env,
                          capture_output=True, text=True, check=False)


def test_as_root_the_missing_packages_are_installed(tmp_path: Path) -> None:
    env, log = _fake_path(tmp_path, uid=0)
    proc = _ensure(env, "base", "test")
    assert proc.returncode == 0, proc.stderr
    calls = log.read_text().splitlines()
    assert calls == ["update -qq", "install -y -qq --no-install-recommends gcc-arm-none-eabi "
                     "libnewlib-arm-none-eabi clang llvm qemu-system-arm"]
    assert "installing system packages: gcc-arm-none-eabi" in proc.stdout
    again = _ensure(env, "base", "test")  # now everything is there: silent, no apt-get
    assert (again.returncode, again.stdout, again.stderr) == (0, "", "")
    assert len(log.read_text().splitlines()) == 2


def test_as_a_user_one_line_says_what_to_install(tmp_path: Path) -> None:
    env, log = _fake_path(tmp_path, uid=1000)
    proc = _ensure(env, "base", "test")
    assert proc.returncode == 1 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1
    assert proc.stderr.startswith("nnvsic: missing system packages")
    assert proc.stderr.rstrip().endswith("sudo apt-get install -y gcc-arm-none-eabi "
                                         "libnewlib-arm-none-eabi clang llvm qemu-system-arm")
    assert not log.exists()
    assert _ensure(env, "base").returncode == 0  # the base group has all it needs


def test_a_failed_install_is_reported(tmp_path: Path) -> None:
    env, log = _fake_path(tmp_path, uid=0)
    (tmp_path / "bin" / "apt-get").write_text(f'#!/bin/sh\necho "$@" >> {log}\n')
    proc = _ensure(env, "test")
    assert proc.returncode == 1
    assert "still missing after apt-get install: gcc-arm-none-eabi" in proc.stderr


def test_the_list_parses_and_make_test_checks_it_first() -> None:
    rows = [ln.split(None, 2) for ln in LIST.read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]
    assert all(len(r) == 3 and set(r[0].split(",")) <= {"base", "test", "bench"} for r in rows)
    packages = {r[1] for r in rows}
    assert {"gcc-arm-none-eabi", "libnewlib-arm-none-eabi", "qemu-system-arm", "cmake",
            "pkg-config", "python3-venv"} <= packages
    dry = subprocess.run(["make", "-n", "--no-print-directory", "test"], cwd=REPO,
                         capture_output=True, text=True, check=True, env=dict(os.environ))
    assert dry.stdout.splitlines()[0] == "tools/ensure-system-packages base test"
    assert _ensure(dict(os.environ), "nonsense-group").returncode == 0  # no row: nothing
    assert _ensure(dict(os.environ)).returncode == 2  # no group: usage
