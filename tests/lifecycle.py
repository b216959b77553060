"""Test helpers for the task lifecycle (docs/runtime.md, "Lifecycle") on both backends."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from modelgen.binding import Controller
from modelgen.contract import PHASE
from modelgen.reference.controller import ReferenceController

Ctrl = Controller | ReferenceController


def set_lifecycle(ctrl: Ctrl, **values: float) -> None:
    """Fields of ``nnvsic_lifecycle``, through the checked path of each backend."""
    if isinstance(ctrl, Controller):
        for name, value in values.items():
            setattr(ctrl.c_params.lifecycle, name, value)
        ctrl.apply_params()
    else:
        rt = ctrl.runtime  # a copy
        rt.lifecycle.update(values)
        ctrl.runtime = rt


def to_hold(ctrl: Ctrl, inputs: Callable[[], dict[str, Any]], max_steps: int = 200) -> int:
    """GRASP, then steps of ``inputs()`` until the phase is HOLD; returns the steps taken.

    The stand-off and the ramp are set to 0 first, so the squeeze of the tests of the safety
    layer (which ran from cycle 0 before the lifecycle) starts within a few cycles: the tare
    at rest (when on), one cycle of approach, one of squeeze.
    """
    set_lifecycle(ctrl, standoff=0.0, ramp_time=0.0)
    assert ctrl.command("grasp") == 0
    for k in range(max_steps):
        if ctrl.phase == PHASE["HOLD"]:
            return k
        ctrl.step(**inputs())
    raise AssertionError(f"no HOLD after {max_steps} steps (phase {ctrl.phase_name})")
