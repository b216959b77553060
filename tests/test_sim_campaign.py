"""The campaign's acceptance checks (issue 5): one NNVSIC set tracks all objects; backends agree.

One NNVSIC parameter set tracks all four objects, and the Python and C backends give the same
metrics on a whole case. Slow-ish: four 90 s closed loops with the C backend (about 10 s each)
and one 20 s case on both backends.
"""

from __future__ import annotations

import math

import pytest

from modelgen.sim.run import run_case
from modelgen.sim.scenarios import OBJECTS
from tests.tolerances import BACKEND_METRICS_REL


@pytest.mark.parametrize("obj", list(OBJECTS))
def test_nnvsic_steady_state_error_within_10_percent(obj: str) -> None:
    res = run_case(obj, "circle", "nnvsic", backend="c")
    m = res.metrics
    assert not m["dropped"]
    assert m["steady_state_error_N"] < 0.1 * res.scenario.f_d
    assert m["settling_time_s"] is not None


def test_python_and_c_backends_give_the_same_metrics() -> None:
    runs = [run_case("plastic", "circle", "nnvsic", backend=b, duration=20.0, seed=3)
            for b in ("c", "python")]
    c, py = (r.metrics for r in runs)
    keys = ("settling_time_s", "steady_state_error_N", "overshoot_pct", "iae_Ns", "rmse_N")
    for key in keys:
        a, b = c[key], py[key]
        assert (a is None) == (b is None), key
        if a is not None:
            assert math.isfinite(a)
            assert abs(a - b) <= BACKEND_METRICS_REL * max(1.0, abs(b)), (key, a, b)
