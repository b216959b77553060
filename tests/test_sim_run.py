"""The closed loop, the campaign and the simulate/campaign command line."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from modelgen.cli import main
from modelgen.experiments.campaign import Case, run_campaign, variant_params
from modelgen.experiments.case import run_case
from modelgen.experiments.metrics import force_metrics
from modelgen.sim.loop import make_controller
from modelgen.sim.trace import TRACE_COLUMNS

DEFAULT_LIBRARY = Path(__file__).resolve().parents[1] / "build" / "libnnvsic.so"
FIVE = ("settling_time_s", "steady_state_error_N", "overshoot_pct", "iae_Ns", "rmse_N")


def test_closed_loop_reaches_contact_python() -> None:
    """Reference backend, 3 s on the plastic box: the tools close the gap and squeeze it."""
    res = run_case("plastic", "circle", "nnvsic", backend="python", duration=3.0, seed=1)
    tr = res.trace
    assert tr.data.shape == (600, len(TRACE_COLUMNS))
    assert np.all(np.isfinite(tr.data))
    m = res.metrics
    assert m["contact_time_s"] is not None and m["contact_time_s"] < 2.0
    assert tr["f_I"][-1] > 20.0
    # f_I is the controller's view of the true squeeze
    assert abs(tr["f_I"][-1] - tr["f_true"][-1]) < 2.0
    # the metrics start with the squeeze (after the tare at rest and the approach)
    assert m["squeeze_phase_s"] == pytest.approx(0.6)
    again = force_metrics(tr["t"], tr["f_I"], 40.0, t0=m["squeeze_phase_s"], t_dist=None)
    assert again.iae_Ns == pytest.approx(m["iae_Ns"])
    assert force_metrics(tr["t"], tr["f_I"], 40.0, t_dist=None).iae_Ns > again.iae_Ns + 20.0


@pytest.mark.skipif(not DEFAULT_LIBRARY.exists(), reason="needs make build")
def test_backends_agree_on_a_short_run() -> None:
    runs = [run_case("cardboard", "circle", "cic", backend=b, duration=1.5, seed=2)
            for b in ("c", "python")]
    a, b = (r.trace["f_I"] for r in runs)
    assert np.max(np.abs(a - b)) < 1e-6 * max(1.0, float(np.max(np.abs(a))))


def test_variant_params_change_only_the_law() -> None:
    ctrl = make_controller("python", "nnvsic")
    changed = variant_params(ctrl, "nnvsic-paper")
    assert "nnvsic_sign" in changed and float(changed["nnvsic_sign"][0]) == 1.0
    assert all(k.startswith("nnvsic_") for k in changed)
    assert variant_params(ctrl, "nnvsic") == {}


def _one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's own errors
        rc = int(exc.code or 0)
    err = capsys.readouterr().err
    assert rc != 0
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert lines and lines[-1].startswith(("nnvsic: error:", "nnvsic simulate: error:",
                                           "nnvsic campaign: error:"))
    return lines[-1]


def test_cli_bad_arguments(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    base = ["simulate", "--trajectory", "circle", "--method", "nnvsic", "--backend", "python",
            "--out", str(tmp_path / "x")]
    assert "rock" in _one_line_error(capsys, [*base, "--object", "rock"])
    line = _one_line_error(capsys, [*base, "--object", "sponge", "--stiffness", "-5"])
    assert line == "nnvsic: error: --stiffness must be > 0, got -5"
    assert "--duration" in _one_line_error(capsys, [*base, "--object", "sponge",
                                                    "--duration", "-1"])
    assert "not found" in _one_line_error(capsys, [*base, "--object", "sponge", "--config",
                                                   str(tmp_path / "missing.toml")])
    assert "unknown field" in _one_line_error(capsys, [*base, "--object", "sponge", "--set",
                                                       "plant.obj.colour=3"])
    assert "--param: unknown name 'zeta' (valid: scene.dt," in _one_line_error(
        capsys, [*base, "--object", "sponge", "--duration", "0.01", "--param", "zeta=1"])
    assert "--jobs" in _one_line_error(capsys, ["campaign", "--out", str(tmp_path / "c"),
                                                "--jobs", "0"])
    assert not (tmp_path / "x").exists()


def test_cli_simulate_writes_metrics_trace_plots(capsys: pytest.CaptureFixture[str],
                                                 tmp_path: Path) -> None:
    out = tmp_path / "sim"
    rc = main(["simulate", "--object", "cardboard", "--trajectory", "circle", "--method",
               "nnvsic", "--backend", "python", "--duration", "12", "--seed", "3",
               "--out", str(out)])
    assert rc == 0
    assert "settling_time_s" in capsys.readouterr().out
    m = json.loads((out / "metrics.json").read_text())
    for key in FIVE:
        assert isinstance(m[key], float) and math.isfinite(m[key]), key
    assert m["scenario"]["plant"]["obj"]["stiffness"] == 4500.0
    with (out / "trace.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:4] == ["t", "f_I", "f_d", "K"]
    assert len(rows) == 1 + 2400
    for png in ("force.png", "stiffness.png", "object.png", "tools_3d.png"):
        assert (out / png).read_bytes()[:4] == b"\x89PNG"


def test_campaign_small(tmp_path: Path) -> None:
    cases = [Case("plastic", "circle", "cic"), Case("plastic", "circle", "nnvsic"),
             Case("plastic", "circle", "nnvsic-paper")]
    res = run_campaign(tmp_path, backend="python", duration=2.0, cases=cases, progress=False)
    assert [r.case for r in res] == cases
    table = (tmp_path / "table.md").read_text()
    assert "| Plastic box | Circle | NNVSIC |" in table
    assert "(47.11)" in table  # the paper's NNVSIC overshoot beside ours
    assert "| Plastic box | Circle | NNVSIC, printed law |" in table  # an ablation row
    assert "Steady-state error" not in table.split("### Table 3")[0]  # not beside the paper
    doc = json.loads((tmp_path / "results.json").read_text())
    assert len(doc["cases"]) == 3 and doc["cases"][0]["paper"]["iae_Ns"] == 584.98
    assert (tmp_path / "force_plastic_circle.png").exists()
    assert (tmp_path / "radar_hard.png").exists()
    assert (tmp_path / "stiffness_nnvsic.png").exists()
    assert (tmp_path / "traces" / "plastic_circle_cic.csv").exists()


@pytest.mark.parametrize("engine", ["c", "python"])
def test_release_at_ends_the_grasp_and_the_phases_run_the_lifecycle(
        engine: str, tmp_path: Path) -> None:
    """`simulate --release-at S` runs the whole lifecycle, as trace.csv's phase column says.

    idle -> tare -> approach -> squeeze -> hold -> release -> idle; the true squeeze tracks
    f_d in hold and is 0 once the tools backed off.
    """
    out = tmp_path / engine
    backend = "c" if engine == "c" else "python"
    assert main(["simulate", "--object", "plastic", "--trajectory", "circle", "--method",
                 "nnvsic", "--duration", "13", "--release-at", "11", "--engine", engine,
                 "--backend", backend, "--no-plots", "--out", str(out)]) == 0
    with (out / "trace.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    runs = [rows[0]["phase"]]
    for r in rows[1:]:
        if r["phase"] != runs[-1]:
            runs.append(r["phase"])
    assert runs == ["idle", "tare", "approach", "squeeze", "hold", "release", "idle"]
    t = np.array([float(r["t"]) for r in rows])
    f = np.array([float(r["f_true"]) for r in rows])
    phase = np.array([r["phase"] for r in rows])
    first_release = t[phase == "release"][0]
    assert abs(first_release - 11.0) < 1e-9
    held = (t > 5.0) & (t < 11.0)
    assert np.all(np.abs(f[held] - 40.0) < 4.0)  # within 10 % of f_d while it holds
    assert np.all(f[(phase == "idle") & (t > 11.0)] == 0.0)  # backed off: no contact at all
    assert np.all(phase[t > 11.0] != "hold")


def test_release_at_is_checked_and_recorded(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    for bad in ("-1", "nan", "inf"):
        assert main(["simulate", "--object", "plastic", "--trajectory", "circle", "--method",
                     "nnvsic", "--duration", "1", "--release-at", bad, "--no-plots", "--out",
                     str(tmp_path / "x")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--release-at" in err
    assert not (tmp_path / "x").exists()
    assert main(["simulate", "--object", "plastic", "--trajectory", "circle", "--method",
                 "nnvsic", "--duration", "1", "--release-at", "0.5", "--no-plots", "--out",
                 str(tmp_path / "y")]) == 0
    doc = json.loads((tmp_path / "y" / "metrics.json").read_text())
    assert doc["scenario"]["release_at"] == 0.5
