"""The generated example firmware (generated/example_main.c) against the Python twin.

runtime/tests/example_harness.c replaces the example's weak hardware stubs with a simulated
cell and an operator (grasp at cycle 5, a stiff box from 400 to 420 that trips the force
limit, the fault acknowledged at 950, grasp again at 1000, release at 1300) and logs every
``nnvsic_step`` and ``nnvsic_command`` the example makes. The test replays the logged inputs and
commands into :class:`ReferenceController` and compares status, phase, flags, f_I and the
commands, cycle by cycle; it checks the example's state machine (grasp only in IDLE, clear only
in FAULT) and that no tare window ran in a cycle whose command moved. The same holds on the
simulator's trace (both engines).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from modelgen.contract import FLAGS, PHASE, PHASES
from modelgen.reference.controller import ReferenceController
from modelgen.sim.loop import make_controller, simulate
from modelgen.sim.scenarios import make_scenario
from tests.tolerances import RUNTIME_TWIN_REL

REPO = Path(__file__).resolve().parents[1]
FLAGS_C = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion", "-Wdouble-promotion",
           "-Werror", f"-I{REPO / 'runtime' / 'include'}", f"-I{REPO / 'generated'}"]
CYCLES = 1600


@pytest.fixture(scope="module")
def harness_log(tmp_path_factory: pytest.TempPathFactory) -> list[list[str]]:
    if shutil.which("cc") is None:
        pytest.skip("needs a C compiler")
    lib = REPO / "build" / "libnnvsic.a"
    if not lib.is_file():
        subprocess.run(["make", "-s", "build"], cwd=REPO, check=True)
    out = tmp_path_factory.mktemp("example")
    subprocess.run(["cc", *FLAGS_C, "-Dmain=example_main_unused", "-Dnnvsic_step=harness_step",
                    "-Dnnvsic_command=harness_command", "-c",
                    str(REPO / "generated" / "example_main.c"), "-o", str(out / "ex.o")],
                   check=True)
    subprocess.run(["cc", *FLAGS_C, "-c", str(REPO / "runtime" / "tests" / "example_harness.c"),
                    "-o", str(out / "h.o")], check=True)
    subprocess.run(["cc", str(out / "ex.o"), str(out / "h.o"), str(lib), "-lm", "-o",
                    str(out / "harness")], check=True)
    text = subprocess.run([str(out / "harness"), str(CYCLES)], check=True, capture_output=True,
                          text=True, timeout=120).stdout
    return [line.split() for line in text.splitlines()]


def test_example_firmware_runs_the_lifecycle_like_the_twin(harness_log: list[list[str]]) -> None:
    py = ReferenceController.from_config(method="nnvsic")
    n1, n2 = py.layout.n1, py.layout.n2
    phases: list[int] = []
    worst = 0.0
    prev_cmd: tuple[np.ndarray, np.ndarray] | None = None
    for row in harness_log:
        if row[0] == "c":  # a command the example issued after the step of cycle k
            cmd, status = int(row[2]), int(row[3])
            before = py.phase
            assert py.command(cmd) == status, row
            if cmd == 1:  # NNVSIC_CMD_GRASP on the grasp button, in IDLE only
                assert before == PHASE["IDLE"] and status == 0
            if cmd == 4:  # NNVSIC_CMD_CLEAR after the acknowledgement, in FAULT only
                assert before == PHASE["FAULT"] and status == 0
            continue
        assert row[0] == "s", row
        k, status, phase, flags = (int(x) for x in row[1:5])
        v = np.array(row[5:], dtype=float)
        q1, q2 = v[:n1], v[n1:n1 + n2]
        w1, w2 = v[n1 + n2:n1 + n2 + 6], v[n1 + n2 + 6:n1 + n2 + 12]
        seq = v[n1 + n2 + 12:n1 + n2 + 14].astype(int)
        xod, dxod, ddxod = (v[n1 + n2 + 14 + 6 * j:n1 + n2 + 20 + 6 * j] for j in range(3))
        f_i, q_cmd1 = v[n1 + n2 + 32], v[n1 + n2 + 33:2 * n1 + n2 + 33]
        q_cmd2 = v[2 * n1 + n2 + 33:]
        r = py.step(q1, q2, w1, w2, xod, dxod, ddxod, seq1=int(seq[0]), seq2=int(seq[1]))
        assert (r.status, r.phase, r.flags) == (status, phase, flags), (k, r.status_name,
                                                                         r.phase_name)
        for x, y in ((q_cmd1, r.q_cmd1), (q_cmd2, r.q_cmd2),
                     (np.array([f_i]), r.diag["f_I"])):
            worst = max(worst, float(np.max(np.abs(x - y) / (1.0 + np.abs(y)))))
        if flags & FLAGS["TARING"]:  # the tare never runs while the command moves
            ref = prev_cmd if prev_cmd is not None else (q1, q2)
            assert np.array_equal(q_cmd1, ref[0]) and np.array_equal(q_cmd2, ref[1]), k
        prev_cmd = (q_cmd1, q_cmd2)
        phases.append(phase)
    assert worst <= RUNTIME_TWIN_REL
    runs = [PHASES[p] for i, p in enumerate(phases) if i == 0 or phases[i - 1] != p]
    assert runs == ["IDLE", "TARE", "APPROACH", "SQUEEZE", "HOLD", "RETREAT", "FAULT", "IDLE",
                    "TARE", "APPROACH", "SQUEEZE", "HOLD", "RELEASE", "IDLE"], runs


@pytest.mark.parametrize("engine", ["python", "c"])
def test_tare_never_overlaps_a_commanded_motion(engine: str) -> None:
    """On the simulator's trace (GRASP after an idle cycle): TARING only where the command stood."""
    ctrl = make_controller("c", "nnvsic")
    tr = simulate(ctrl, make_scenario("sponge", "circle", duration=1.5, seed=2), engine=engine)
    assert tr.joints is not None
    n = tr.joints.shape[1] // 4 if ctrl.arms[0].n == ctrl.arms[1].n else None
    assert n is not None
    q_meas, q_cmd = tr.joints[:, :2 * n], tr.joints[:, 2 * n:]
    ref = np.vstack([q_meas[:1], q_cmd[:-1]])  # the last command, the measured q at first
    moved = np.any(q_cmd != ref, axis=1)
    taring = (tr["flags"].astype(np.int64) & FLAGS["TARING"]) != 0
    assert np.count_nonzero(taring) >= 30  # the window ran (40 cycles; aborted by no contact)
    assert not np.any(taring & moved)
