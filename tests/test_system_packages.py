"""tools/ensure-system-packages: what ``make test`` installs on a fresh machine, or asks for.

The script runs on a PATH of stand-ins from which chattr, the Arm toolchain and newlib, QEMU,
clang and its sanitizer runtime and llvm are missing, with a fake apt-get that records its
arguments and "installs" stand-ins; ``id`` is faked to run it as root and as a user.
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
REAL = ("bash", "dirname", "python3", "mktemp", "rmdir", "rm", "cat", "chmod")
"""Tools the fake PATH links to the real ones (the scripts' own plumbing)."""

STAND_INS = ("make", "cc", "gcc", "cmake", "pkg-config")
"""Tools already there: stand-ins that read their input and succeed."""

OK = "#!/bin/sh\ncat >/dev/null 2>&1; exit 0\n"

FAKE_APT = """#!/bin/sh
echo "$@" >> "{log}"
ok() {{ printf '#!/bin/sh\\ncat >/dev/null 2>&1; exit 0\\n' > {bin}/$1; chmod +x {bin}/$1; }}
if [ "$1" = install ]; then
    for pkg in "$@"; do
        case "$pkg" in
        e2fsprogs) ok chattr ;;
        gcc-arm-none-eabi) printf '#!/bin/sh\\ncat >/dev/null 2>&1\\ncase "$*" in *rdimon*) \\
test -f {bin}/newlib ;; esac\\n' > {bin}/arm-none-eabi-gcc; chmod +x {bin}/arm-none-eabi-gcc ;;
        libnewlib-arm-none-eabi) : > {bin}/newlib ;;
        qemu-system-arm) ok qemu-system-arm ;;
        clang) printf '#!/bin/sh\\ncat >/dev/null 2>&1\\ncase "$*" in *fuzzer*) \\
test -f {bin}/clang-rt ;; esac\\n' > {bin}/clang; chmod +x {bin}/clang ;;
        libclang-rt-14-dev) : > {bin}/clang-rt ;;
        llvm) ok llvm-profdata; ok llvm-cov ;;
        esac
    done
fi
"""
"""apt-get: records its arguments; ``install`` makes the stand-ins of each package. The Arm
compiler links with ``rdimon.specs`` only once newlib is there, clang links a fuzzer only once
its runtime (libclang-rt) is there: a check that only asked for the binary would pass early."""


def _fake_path(tmp: Path, uid: int) -> tuple[dict[str, str], Path]:
    bin_dir = tmp / "bin"
    bin_dir.mkdir()
    for tool in REAL:  # python3: the interpreter itself (a pyenv shim needs more tools)
        real = str(Path(sys.executable).resolve()) if tool == "python3" else shutil.which(tool)
        if real is None:
            pytest.skip(f"needs {tool}")
        (bin_dir / tool).symlink_to(real)
    for tool in STAND_INS:
        (bin_dir / tool).write_text(OK)
    (bin_dir / "id").write_text(f"#!/bin/sh\necho {uid}\n")
    log = tmp / "apt.log"
    (bin_dir / "apt-get").write_text(FAKE_APT.format(log=log, bin=bin_dir))
    for f in ("id", "apt-get", *STAND_INS):
        (bin_dir / f).chmod(0o755)
    return {"PATH": str(bin_dir), "HOME": str(tmp)}, log


def _rows() -> list[list[str]]:
    return [ln.split(None, 2) for ln in LIST.read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]


MISSING = ("e2fsprogs", "gcc-arm-none-eabi", "libnewlib-arm-none-eabi", "clang",
           "libclang-rt-14-dev", "llvm", "qemu-system-arm")
"""The packages the fake PATH lacks, in the list's order."""


def _missing() -> str:
    order = [r[1] for r in _rows()]
    return " ".join(sorted(MISSING, key=order.index))


def _ensure(env: dict[str, str], *groups: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([shutil.which("bash") or "bash", str(SCRIPT), *groups], env=env,
                          capture_output=True, text=True, check=False)


def test_as_root_the_missing_packages_are_installed(tmp_path: Path) -> None:
    env, log = _fake_path(tmp_path, uid=0)
    proc = _ensure(env, "base", "test")
    assert proc.returncode == 0, proc.stderr
    calls = log.read_text().splitlines()
    assert calls == ["update -qq", f"install -y -qq --no-install-recommends {_missing()}"]
    assert f"installing system packages: {_missing()}" in proc.stdout
    again = _ensure(env, "base", "test")  # now everything is there: silent, no apt-get
    assert (again.returncode, again.stdout, again.stderr) == (0, "", "")
    assert len(log.read_text().splitlines()) == 2


def test_as_a_user_one_line_says_what_to_install(tmp_path: Path) -> None:
    env, log = _fake_path(tmp_path, uid=1000)
    proc = _ensure(env, "base", "test")
    assert proc.returncode == 1 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1
    assert proc.stderr.startswith("nnvsic: missing system packages")
    assert proc.stderr.rstrip().endswith(f"sudo apt-get install -y {_missing()}")
    assert not log.exists()
    assert _ensure(env, "base").returncode == 0  # the base group has all it needs


def test_a_failed_install_is_reported(tmp_path: Path) -> None:
    env, log = _fake_path(tmp_path, uid=0)
    (tmp_path / "bin" / "apt-get").write_text(f'#!/bin/sh\necho "$@" >> {log}\n')
    proc = _ensure(env, "test")
    assert proc.returncode == 1
    assert f"still missing after apt-get install: {_missing()}" in proc.stderr


def test_the_list_parses_and_make_test_checks_it_first() -> None:
    rows = _rows()
    assert all(len(r) == 3 and set(r[0].split(",")) <= {"base", "test", "bench"} for r in rows)
    packages = {r[1] for r in rows}
    assert {"gcc-arm-none-eabi", "libnewlib-arm-none-eabi", "qemu-system-arm", "cmake",
            "pkg-config", "python3-venv"} <= packages
    # the dry run stops later where a sub-make includes what an earlier step generates (the
    # one-method tree of `make fuzz`) on a machine where `make test` never ran: only its first
    # line matters here
    dry = subprocess.run(["make", "-n", "--no-print-directory", "test"], cwd=REPO,
                         capture_output=True, text=True, check=False, env=dict(os.environ))
    assert dry.stdout.splitlines()[0] == "tools/ensure-system-packages base test"
    assert _ensure(dict(os.environ), "nonsense-group").returncode == 0  # no row: nothing
    assert _ensure(dict(os.environ)).returncode == 2  # no group: usage


def test_a_binary_without_its_runtime_is_missing(tmp_path: Path) -> None:
    """Clang without libclang-rt (what --no-install-recommends gives) does not pass its check."""
    env, log = _fake_path(tmp_path, uid=0)
    (tmp_path / "bin" / "apt-get").write_text(
        FAKE_APT.format(log=log, bin=tmp_path / "bin").replace(": > {}/clang-rt".format(
            tmp_path / "bin"), ":"))
    proc = _ensure(env, "test")
    assert proc.returncode == 1
    assert proc.stderr.strip() == "nnvsic: still missing after apt-get install: libclang-rt-14-dev"


def test_no_check_only_asks_for_the_binary() -> None:
    """Each CHECK runs, compiles or links: ``command -v`` alone would pass a broken install."""
    lazy = [r[1] for r in _rows() if r[2].strip().startswith("command -v")]
    assert lazy == []


@pytest.mark.skipif(os.geteuid() != 0 and not shutil.which("clang"), reason="needs clang")
def test_every_check_passes_here_after_make_test_installed_it() -> None:
    """On this machine (``make test`` ran tools/ensure-system-packages first) every row holds."""
    failed = [r[1] for r in _rows() if r[0] != "bench" and subprocess.run(
        ["bash", "-c", r[2]], capture_output=True, check=False).returncode != 0]
    assert failed == []
