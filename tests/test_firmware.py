"""The library as firmware: cross-compiled for Cortex-M, run on QEMU against the reference.

A session fixture writes the reference vectors (firmware/make_vectors.py: the Python
ReferenceController through a 200-cycle closed loop with contact, a NaN fault and the
force-limit retreat), runs firmware/check.py (the checks of ``make firmware-check``, plus the
QEMU test images of firmware/test_main.c) and runs each image under ``qemu-system-arm`` with
semihosting: Cortex-M7 in double on ``mps2-an500``, Cortex-M4F in float32 on ``mps2-an386``.
The tests then compare every cycle's q_cmd1, q_cmd2, diag f_I and status with the reference.
Skipped, with the reason, when the Arm toolchain (with newlib) or QEMU is missing; .ci/run
installs them.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tests.tolerances import FIRMWARE_DOUBLE_REL, FIRMWARE_F32_FI_ABS, FIRMWARE_F32_Q_ABS

REPO_ROOT = Path(__file__).resolve().parents[1]
BUILD_FW = REPO_ROOT / "build" / "fw"
QEMU_TIMEOUT = 120.0
"""Seconds before a QEMU run counts as hung (a run takes well under a second)."""
MACHINES = {"m7": "mps2-an500", "m4f": "mps2-an386"}
"""QEMU machine of each firmware target of firmware/check.py."""
LIBM_STACK_ALLOWANCE = 512
"""Bytes the libm frames (not in the static bound) may add to the measured stack: newlib's
sin/cos/exp and their argument reduction take a few hundred bytes at most."""
INSTALL_HINT = "apt-get install -y gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm"


@dataclass
class QemuRun:
    """Outputs of one test image under QEMU."""

    status: np.ndarray
    f_i: np.ndarray
    q_cmd1: np.ndarray
    q_cmd2: np.ndarray
    stack: int
    real_size: int
    seconds: float


@dataclass
class Firmware:
    """Everything the session fixture produced."""

    expected: dict[str, np.ndarray]
    report: dict[str, dict[str, Any]]
    runs: dict[str, QemuRun]
    seconds: dict[str, float]


def _missing() -> str | None:
    """Why the firmware tests cannot run here, or None."""
    for tool in ("arm-none-eabi-gcc", "qemu-system-arm"):
        if shutil.which(tool) is None:
            return f"{tool} not found (install: {INSTALL_HINT})"
    specs = subprocess.run(["arm-none-eabi-gcc", "-print-file-name=rdimon.specs"],
                           capture_output=True, text=True, check=False).stdout.strip()
    if not Path(specs).is_absolute():
        return f"newlib for arm-none-eabi not found (install: {INSTALL_HINT})"
    return None


def _run(cmd: list[str], timeout: float) -> tuple[str, float]:
    start = time.monotonic()
    try:
        proc = subprocess.run(cmd, cwd=REPO_ROOT, capture_output=True, text=True,
                              stdin=subprocess.DEVNULL, timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        pytest.fail(f"timed out after {timeout:.0f} s: {' '.join(cmd)}")
    elapsed = time.monotonic() - start
    if proc.returncode != 0:
        pytest.fail(f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stdout}{proc.stderr}")
    return proc.stdout, elapsed


def _parse(text: str, nq1: int, nq2: int, seconds: float) -> QemuRun:
    lines = text.splitlines()
    begin = [ln for ln in lines if ln.startswith("nnvsic-fw-test begin ")]
    assert begin and "nnvsic-fw-test end" in lines, f"incomplete QEMU output:\n{text[-2000:]}"
    real_size = int(begin[0].split()[3])
    rows = [ln.split()[1:] for ln in lines if ln.startswith("c ")]
    assert all(len(r) == 3 + nq1 + nq2 for r in rows)
    data = np.array([[float(x) for x in r] for r in rows])
    stack = [int(ln.split()[1]) for ln in lines if ln.startswith("stack ")]
    return QemuRun(status=data[:, 1].astype(int), f_i=data[:, 2], q_cmd1=data[:, 3:3 + nq1],
                   q_cmd2=data[:, 3 + nq1:], stack=stack[0], real_size=real_size,
                   seconds=seconds)


@pytest.fixture(scope="session")
def firmware() -> Firmware:
    reason = _missing()
    if reason is not None:
        pytest.skip(f"firmware tests need the Arm toolchain and QEMU: {reason}")
    seconds: dict[str, float] = {}
    _, seconds["vectors"] = _run([sys.executable, "-m", "firmware.make_vectors",
                                  "--out", str(BUILD_FW)], 300.0)
    _, seconds["check"] = _run([sys.executable, "firmware/check.py", "--quiet",
                                "--no-single-method", "--vectors", str(BUILD_FW / "vectors.h")],
                               600.0)
    vec = json.loads((BUILD_FW / "vectors.json").read_text())
    exp = vec["expected"]
    expected = {k: np.array([e[k] for e in exp]) for k in ("q_cmd1", "q_cmd2")}
    expected["f_I"] = np.array([e["f_I"][0] for e in exp])
    expected["status"] = np.array([int(e["status"][0]) for e in exp])
    nq1, nq2 = expected["q_cmd1"].shape[1], expected["q_cmd2"].shape[1]
    report = {t["target"]: t for t in
              json.loads((BUILD_FW / "report.json").read_text())["targets"]}
    runs = {}
    for target, machine in MACHINES.items():
        elf = report[target]["test_image"]
        out, sec = _run(["qemu-system-arm", "-M", machine, "-nographic", "-monitor", "none",
                         "-semihosting-config", "enable=on,target=native", "-kernel", elf],
                        QEMU_TIMEOUT)
        runs[target] = _parse(out, nq1, nq2, sec)
        seconds[f"qemu {target}"] = sec
    return Firmware(expected, report, runs, seconds)


def _max_errors(run: QemuRun, exp: dict[str, np.ndarray]) -> dict[str, float]:
    return {"q_cmd1": float(np.max(np.abs(run.q_cmd1 - exp["q_cmd1"]))),
            "q_cmd2": float(np.max(np.abs(run.q_cmd2 - exp["q_cmd2"]))),
            "f_I": float(np.max(np.abs(run.f_i - exp["f_I"])))}


def test_vectors_cover_the_safety_layer(firmware: Firmware) -> None:
    """The loop reaches ok, NaN-fault and force-limit cycles (else it tests less).

    The approach of the lifecycle (0.05 m/s) is gentle enough that no command is limited
    (NNVSIC_W_CMD_LIMITED is covered by the C tests and the fuzz driver).
    """
    statuses = set(firmware.expected["status"].tolist())
    assert {0, -3, -7} <= statuses
    assert np.max(firmware.expected["f_I"]) > 10.0  # in contact before the limit trips


def test_firmware_check_passes(firmware: Firmware) -> None:
    """Both targets built, linked, and need nothing beyond libm (checked by check.py too)."""
    allowed = {f + s for f in ("sin", "cos", "exp", "sqrt", "fabs", "fmin", "fmax")
               for s in ("", "f")} | {"memcpy", "memset"}
    for target, rep in firmware.report.items():
        assert rep["problems"] == [], target
        assert set(rep["external_symbols"]) <= allowed, target
        assert rep["stack"]["bytes"] > 0 and rep["library"]["text"] > 0
    # the float32 build does single-precision math only (no double libm, no soft-float)
    assert all(s.endswith("f") or s.startswith("mem")
               for s in firmware.report["m4f"]["external_symbols"])


def test_example_main_is_not_in_the_library() -> None:
    mk = (REPO_ROOT / "generated" / "nnvsic_generated.mk").read_text()
    srcs = [ln for ln in mk.splitlines() if ln.startswith("NNVSIC_GENERATED_SRCS")]
    assert srcs and all("example_main" not in ln for ln in srcs)
    assert (REPO_ROOT / "generated" / "example_main.c").is_file()


def test_m7_double_matches_reference(firmware: Firmware) -> None:
    run, exp = firmware.runs["m7"], firmware.expected
    assert run.real_size == 8
    np.testing.assert_array_equal(run.status, exp["status"])
    for key, got in (("q_cmd1", run.q_cmd1), ("q_cmd2", run.q_cmd2), ("f_I", run.f_i)):
        ref = exp[key]
        assert np.all(np.abs(got - ref) <= FIRMWARE_DOUBLE_REL * (1.0 + np.abs(ref))), key


def test_m4f_float32_matches_reference(firmware: Firmware) -> None:
    run, exp = firmware.runs["m4f"], firmware.expected
    assert run.real_size == 4
    np.testing.assert_array_equal(run.status, exp["status"])
    err = _max_errors(run, exp)
    assert err["q_cmd1"] <= FIRMWARE_F32_Q_ABS and err["q_cmd2"] <= FIRMWARE_F32_Q_ABS, err
    assert err["f_I"] <= FIRMWARE_F32_FI_ABS, err


def test_measured_stack_within_static_bound(firmware: Firmware) -> None:
    """QEMU's high-water mark of nnvsic_step against check.py's bound from the .su frames."""
    for target, run in firmware.runs.items():
        bound = firmware.report[target]["stack"]["bytes"]
        assert 0 < run.stack <= bound + LIBM_STACK_ALLOWANCE, (target, run.stack, bound)


def test_report(firmware: Firmware) -> None:
    """Write the measurements to build/fw/qemu_report.json."""
    rows = {t: {"max_abs_error": _max_errors(r, firmware.expected), "stack_measured": r.stack,
                "stack_bound": firmware.report[t]["stack"]["bytes"], "qemu_seconds": r.seconds}
            for t, r in firmware.runs.items()}
    summary = {"targets": rows, "seconds": firmware.seconds}
    (BUILD_FW / "qemu_report.json").write_text(json.dumps(summary, indent=2))


def test_flash_goals_and_method_names() -> None:
    """check.py's flash goals: met/missed per target, the largest single-method build counts."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("nnvsic_fw_check",
                                                  REPO_ROOT / "firmware" / "check.py")
    assert spec is not None and spec.loader is not None
    check: Any = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = check  # dataclasses look their module up
    spec.loader.exec_module(check)

    assert check.method_names() == ["cic", "vdic", "vsic", "nnvsic"]
    stack = check.StackReport(0, [], [], [])

    def rep(target: str, build: str, text: int) -> check.TargetReport:
        return check.TargetReport(target, "", check.Sizes(text, 0, 0), check.Sizes(0, 0, 0), [],
                                  stack, build=build)

    reports = [rep("m7", "all", 95_000), rep("m7", "cic", 20_000), rep("m7", "nnvsic", 57_000),
               rep("m4f", "all", 97_000), rep("m4f", "cic", 50_000)]
    goals = check.flash_goals(reports)
    assert [ok for _, ok in goals] == [True, False, False, True]
    assert "largest: nnvsic, 57,000 B" in goals[1][0]
    assert check.flash_goals(reports[:1]) == [(goals[0][0], True)]  # no single-method row
