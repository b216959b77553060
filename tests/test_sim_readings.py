"""The readings of Eq. 27-28 (experiments/law_readings.py): what docs/paper.md says of them.

Six 90 s cases on the compiled loop (about 3 s), and the params each reading changes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from modelgen.config import load_config
from modelgen.errors import NnvsicError
from modelgen.experiments import law_readings as rd
from modelgen.sim.loop import make_controller

ROOT = Path(__file__).resolve().parents[1]
BETA1 = load_config().nnvsic.beta1


def test_each_reading_changes_what_it_says() -> None:
    ctrl = make_controller("c", "nnvsic")
    assert rd.reading_params(ctrl, "ours") == {}
    p = rd.reading_params(ctrl, "eq28")
    assert float(p["nnvsic_sign"][0]) == 1.0 and float(p["nnvsic_project"][0]) == 0.0
    assert float(p["nnvsic_rate_c"][0]) == 1.0 and float(p["nnvsic_leak0"][0]) == 0.0
    assert float(rd.reading_params(ctrl, "eq28-descent")["nnvsic_sign"][0]) == -1.0
    assert float(rd.reading_params(ctrl, "offset")["nnvsic_error_term"][0]) == 1.0
    assert float(rd.reading_params(ctrl, "stiffness")["nnvsic_output"][0]) == 1.0
    assert set(rd.reading_params(ctrl, "printed-sign")) == {"nnvsic_sign"}
    with pytest.raises(NnvsicError, match="unknown reading"):
        rd.reading_params(ctrl, "nope")


def test_the_sign_of_beta2_decides_and_k_is_not_fig_24() -> None:
    rows = rd.run_readings(("eq28", "printed-sign", "eq28-descent"), ("plastic", "sponge"))
    by = {(r.reading, r.obj): r for r in rows}
    for obj in ("plastic", "sponge"):
        eq28 = by[("eq28", obj)]
        assert not eq28.tracked and eq28.failure == "dropped"
        assert eq28.k_min < -30000.0 and eq28.k_end < -4000.0  # not Fig. 24's 13,500 -> 0
        printed = by[("printed-sign", obj)]
        # K climbs to Fig. 24's start (13,500 N/m) within the first 10 s, and drops the box
        # (since the lifecycle's f_d ramp it gets there later than 1 s into the squeeze)
        assert not printed.tracked and printed.k_max_10s > 9000.0
        descent = by[("eq28-descent", obj)]
        assert descent.tracked and abs(descent.k_end) < 10.0
        # the paper's stability condition (docs/paper.md): the printed law breaks it on every
        # cycle; the descent reaches it once Gamma has faded to 0, margin beta_1/2
        assert eq28.lyap_violated == 1.0 and printed.lyap_violated == 1.0
        assert eq28.lyap_min is not None and eq28.lyap_min < 0.0
        assert descent.lyap_violated is not None and 0.0 < descent.lyap_violated < 1.0
        lyap = descent.trace["lyap"]
        assert lyap[-1] == pytest.approx(BETA1 / 2.0, rel=1e-6)
    text = rd.readings_markdown(rows)
    assert "| `eq28` | +β₂ΓᵀΔf | Γᵀė | force | printed | 0/2 (dropped) | never |" in text
    paper = (ROOT / "docs" / "paper.md").read_text()
    assert "| `eq28` | +β₂ΓᵀΔf | Γᵀė | force | printed | 0/4 (dropped) | never |" in paper
    assert text.splitlines()[0].endswith("| Lyapunov margin min (1/s) | cycles violating it |")
    assert "| -2,000 … -2,000 | 100.0 … 100.0 % |" in text.split("`eq28`")[1].splitlines()[0]


def test_readings_cli_refuses_a_file_as_out(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "f"
    f.write_text("x")
    assert rd.main(["--out", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"readings: error: --out {f} is not a folder"]
    assert np.isfinite(rd.READINGS["ours"].params.get("nnvsic_sign", 0.0))
