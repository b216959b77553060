"""Closed-loop checks of the object level: the HIC's force mode and the grasp torque rows.

The random equivalence tests hold C and the reference together, but both could carry the
same sign error; these run the controller against the plant and check what physics says:

- in force mode (mu_x = 0, mu_f = 1, f_ed = 0) the commanded object x_om ignores x_od and
  yields to the external force: M_o x'' + B_o x' = f_e, so a push moves it by the push's
  impulse over B_o, and it stays there (no spring); in position mode it comes back to x_od;
- a torque on the object (applied to the plant's object, felt by the tools only through their
  grips, i.e. through the lever arms l_i x f_i and the patch torques) shows in f_e with its
  own sign and magnitude (less the dead band), and the HIC rolls the commanded object with it
  (compliance), by f_e / K_o.

Costs: two 30 s cases on the compiled loop (about 1 s) and two 7 s cases on the Python loop
(about 1 s each), which the torque needs to reach the plant's object.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest

from modelgen.config import load_config
from modelgen.experiments.case import run_case
from modelgen.sim.plants import analytic as plant_mod

PUSH = "[[15, 2, -20]]"
"""One push of 20 N down at 15 s for 2 s (sin^2 profile), on the cardboard box."""

FORCE_MODE = {"hic_mu_x": 0.0, "hic_mu_f": 1.0}

IMPULSE_REL = 0.02
"""Relative tolerance of the force-mode displacement against impulse / B_o: the HIC is
integrated by semi-implicit Euler at 5 ms, and its inertia M_o carries a small velocity past
the end of the window (measured 0.1 %)."""


def _at(t: npt.NDArray[np.float64], ts: float) -> int:
    return min(int(np.searchsorted(t, ts)), int(t.size) - 1)


def test_force_mode_yields_to_a_push_and_ignores_x_od() -> None:
    cfg = load_config()
    res = run_case("cardboard", "circle", "cic", backend="c", duration=30.0,
                   overrides={"plant.pushes": PUSH}, params=FORCE_MODE)
    tr, t = res.trace, res.trace["t"]
    assert not res.metrics["dropped"]
    assert res.metrics["steady_state_error_true_N"] < 0.05 * res.scenario.f_d
    # x_od moves along the circle; x_om does not follow it (mu_x = 0)
    after = t > 10.0
    assert np.ptp(tr["des_x"][after]) > 0.09
    assert np.ptp(tr["cmd_x"][after]) < 1e-3
    # the push: M_o z'' + B_o z' = f_e,z moves x_om by the impulse of f_e over B_o
    i0, i1 = _at(t, 14.9), _at(t, 20.0)
    sel = slice(i0, i1 + 1)
    impulse = float(np.trapezoid(tr["fe_fz"][sel], t[sel]))
    assert impulse < -15.0  # down: the arms carry most of the 20 N s push
    dz = float(tr["cmd_z"][i1] - tr["cmd_z"][i0])
    assert dz == pytest.approx(impulse / cfg.hic.B[2], rel=IMPULSE_REL)
    # no spring in force mode: it stays where the push left it
    assert abs(float(tr["cmd_z"][-1] - tr["cmd_z"][i1])) < 1e-3


def test_force_mode_drifts_against_a_desired_external_force() -> None:
    """With f_ed and nothing to push against, x_om drifts at -f_ed / B_o (f_e stays 0)."""
    cfg = load_config()
    f_ed = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]
    res = run_case("cardboard", "circle", "cic", backend="c", duration=20.0,
                   overrides={"plant.pushes": "[]"}, params={**FORCE_MODE, "hic_f_ed": f_ed})
    tr, t = res.trace, res.trace["t"]
    assert not res.metrics["dropped"]
    sel = (t >= 12.0) & (t <= 18.0)
    slope = float(np.polyfit(t[sel], tr["cmd_z"][sel], 1)[0])
    assert slope == pytest.approx(-f_ed[2] / cfg.hic.B[2], rel=0.05)
    assert np.ptp(tr["cmd_x"][t > 10.0]) < 1e-3


def test_position_mode_comes_back_to_x_od_after_the_push() -> None:
    res = run_case("cardboard", "circle", "cic", backend="c", duration=30.0,
                   overrides={"plant.pushes": PUSH})
    tr, t = res.trace, res.trace["t"]
    i0, i1 = _at(t, 14.9), _at(t, 17.0)
    assert float(tr["cmd_z"][i1] - tr["des_z"][i1]) < -0.005  # it yields during the push
    assert abs(float(tr["cmd_z"][-1] - tr["des_z"][-1])) < 2e-3  # then K_o brings it back
    assert abs(float(tr["cmd_z"][i0] - tr["des_z"][i0])) < 2e-3


@pytest.mark.parametrize("tau", [3.0, -3.0])
def test_grasp_torque_rows_feel_a_torque_on_the_object(monkeypatch: pytest.MonkeyPatch,
                                                       tau: float) -> None:
    """A torque tau about x of {W} on the held object from 4 s: f_e shows it, x_om rolls."""
    cfg = load_config()
    original = plant_mod.Plant._contacts
    extra = np.array([0.0, 0.0, 0.0, tau, 0.0, 0.0])

    def with_torque(self: plant_mod.Plant, commit: bool) -> npt.NDArray[np.float64]:
        net = original(self, commit)
        if commit and self.released and self.t >= 4.0:
            net = net + extra
        return net

    monkeypatch.setattr(plant_mod.Plant, "_contacts", with_torque)
    res = run_case("cardboard", "circle", "cic", backend="c", engine="python", duration=7.0,
                   overrides={"plant.pushes": "[]"})
    tr, t = res.trace, res.trace["t"]
    assert not res.metrics["dropped"]
    before, late = t < 3.9, t > 5.5
    assert np.max(np.abs(tr["fe_tx"][before])) == 0.0  # inside the dead band
    felt = float(np.mean(tr["fe_tx"][late]))
    # the object is held still: the tools carry the whole torque, less f_e's dead band
    db = cfg.split.fe_deadband_torque
    assert felt == pytest.approx(tau - np.sign(tau) * db, rel=0.1)
    assert np.max(np.abs(tr["fe_ty"][late])) < 0.1 * abs(tau)
    # compliance: the commanded roll follows the torque, towards f_e / K_o
    roll = tr["cmd_roll"] - tr["des_roll"]
    assert np.sign(roll[-1]) == np.sign(tau)
    assert float(roll[-1]) == pytest.approx(felt / cfg.hic.K[3], rel=0.3)
