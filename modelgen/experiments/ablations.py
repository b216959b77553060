"""The ablations: named variants of a controller method that the campaign and the sweep share.

An ablation runs one of the four methods of :data:`modelgen.cycle_layout.METHODS` with some
fields of its config section changed, and nothing else. Its name says what it is:

| name | method | what changes |
| --- | --- | --- |
| ``nnvsic-frozen`` | nnvsic | WNN adaptation off: every WNN rate 0, theta stays theta0 |
| ``nnvsic-paper`` | nnvsic | Eq. 28 as printed: ``[nnvsic] law = "paper_exact"`` |
| ``vsic-printed`` | vsic | K grows with the force error: ``[vsic] law = "printed"`` |
| ``vdic-nohold`` | vdic | Phi adapts without contact: ``[vdic] hold_without_contact = false`` |
| ``vdic-sample`` | vdic | sigma per 5 ms sample: ``[vdic] time_base = "sample"`` |
| ``vsic-descent`` | vsic | K on e, falling with the force error: ``[vsic] law = "descent"`` |
| ``cic-matched`` | cic | CIC with NNVSIC's own M and B (``[cic] M, B = [nnvsic] M, B``) |
| ``nnvsic-trained`` | nnvsic | WNN trained on another object, then frozen (below) |

``cic-matched`` asks whether the WNN beats a plain damper when the damping is the same: CIC's
own B (3000 N s/m by default) is not NNVSIC's (4600). ``nnvsic-trained`` asks whether
adaptation beats a *good* frozen network, not only θ₀: the case first runs NNVSIC on the
object of :data:`TRAINED_ON` (same trajectory, seed and plant), takes the θ both arms reached
at its end (their mean: ``nnvsic_theta0`` is one vector for both arms), and then runs the case
with every WNN rate 0 and θ₀ = that θ (:func:`trained_theta`). The training run happens inside
the case (it costs one more run), so the case stays one task.

A *label* is a method or an ablation name. The changes reach the controller only through its
``params`` vector (:func:`ablation_params`): nothing is regenerated or rebuilt.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from modelgen.contract import ControllerLike
from modelgen.cycle_layout import METHODS, default_params
from modelgen.errors import NnvsicError

__all__ = ["ABLATIONS", "LABELS", "TRAINED_ON", "Ablation", "ablation_params", "check_labels",
           "method_of", "trained_on", "trained_theta"]


@dataclass(frozen=True)
class Ablation:
    """One ablation of :data:`ABLATIONS`.

    Attributes
    ----------
    method : str
        The controller method that runs (one of ``METHODS``).
    section : str
        The config section whose fields change (``nnvsic``, ``vsic``, ``vdic``, ...).
    changes : mapping of str to value
        Field name -> new value in that section.
    what : str
        One line: what the ablation is.
    copy : mapping of str to str
        Field name -> ``section.field`` of the same config whose value it takes.
    trained : bool
        θ₀ is the θ of a training run on another object (:func:`trained_theta`).
    """

    method: str
    section: str
    changes: Mapping[str, Any] = field(default_factory=dict)
    what: str = ""
    copy: Mapping[str, str] = field(default_factory=dict)
    trained: bool = False


ABLATIONS: dict[str, Ablation] = {
    "nnvsic-frozen": Ablation("nnvsic", "nnvsic", {"rate_c": 0.0, "rate_b": 0.0, "rate_w": 0.0},
                              "NNVSIC with the WNN frozen at theta0 (every WNN rate 0)"),
    "nnvsic-paper": Ablation("nnvsic", "nnvsic", {"law": "paper_exact"},
                             "NNVSIC with Eq. 28 as printed (law = paper_exact)"),
    "vsic-printed": Ablation("vsic", "vsic", {"law": "printed"},
                             "VSIC with K growing with the force error (law = printed)"),
    "vdic-nohold": Ablation("vdic", "vdic", {"hold_without_contact": False},
                            "VDIC whose Phi adapts without contact"),
    "vdic-sample": Ablation("vdic", "vdic", {"time_base": "sample"},
                            "VDIC with sigma per t_ref sample (time_base = sample)"),
    "vsic-descent": Ablation("vsic", "vsic", {"law": "descent"},
                             "VSIC with K on e and falling with the force error (law = descent)"),
    "cic-matched": Ablation("cic", "cic", {}, "CIC with NNVSIC's own M and B",
                            copy={"M": "nnvsic.M", "B": "nnvsic.B"}),
    "nnvsic-trained": Ablation("nnvsic", "nnvsic", {"rate_c": 0.0, "rate_b": 0.0, "rate_w": 0.0},
                               "NNVSIC with the WNN trained on another object, then frozen",
                               trained=True),
}
"""Ablation name -> :class:`Ablation`; the one registry of the campaign and the sweep."""

LABELS: tuple[str, ...] = (*METHODS, *ABLATIONS)
"""Every label: the four methods, then the ablations."""


def method_of(label: str) -> str:
    """The controller method that a label runs.

    Raises
    ------
    NnvsicError
        For an unknown label.
    """
    if label in ABLATIONS:
        return ABLATIONS[label].method
    if label in METHODS:
        return label
    raise NnvsicError(f"unknown method '{label}' (known: {', '.join(LABELS)})")


def check_labels(labels: Sequence[str]) -> tuple[str, ...]:
    """The labels, checked known and without duplicates, in the given order.

    Raises
    ------
    NnvsicError
        For an empty list, an unknown label or a repeated one.
    """
    if not labels:
        raise NnvsicError("--methods: the list is empty")
    seen: list[str] = []
    for label in labels:
        method_of(label)
        if label in seen:
            raise NnvsicError(f"--methods: '{label}' is given twice")
        seen.append(label)
    return tuple(seen)


def ablation_params(ctrl: ControllerLike, label: str) -> dict[str, Any]:
    """The ``params`` fields of ``ctrl`` that the ablation ``label`` changes, with their values.

    The fields are those where the params of the changed config differ from the params of the
    controller's own config (:func:`modelgen.cycle_layout.default_params`); a method (no
    ablation) changes nothing.

    Returns
    -------
    dict of str to ndarray
        Params field name -> its new value (1-D).
    """
    method_of(label)
    if label not in ABLATIONS:
        return {}
    abl = ABLATIONS[label]
    cfg = ctrl.cfg
    copied = {k: getattr(getattr(cfg, src.split(".")[0]), src.split(".")[1])
              for k, src in abl.copy.items()}
    new_sec = dataclasses.replace(getattr(cfg, abl.section), **abl.changes, **copied)
    cfg2 = dataclasses.replace(cfg, **{abl.section: new_sec})
    lay = ctrl.layout.params
    base = lay.unpack(default_params(cfg, ctrl.arms))
    var = lay.unpack(default_params(cfg2, ctrl.arms))
    return {k: var[k] for k in base if not np.array_equal(base[k], var[k])}


TRAINED_ON: dict[str, str] = {"plastic": "cardboard", "cardboard": "plastic",
                              "sponge": "balloon", "balloon": "sponge"}
"""Object of Table 1 -> the object that ``nnvsic-trained`` trains on: the other one of its
class (hard or soft), the closest that is not the object itself."""


def trained_on(obj: str, hard: bool) -> str:
    """The training object of ``obj`` (:data:`TRAINED_ON`).

    A user's object trains on the first preset of its class: plastic for a hard one, sponge
    for a soft one.
    """
    return TRAINED_ON.get(obj, "plastic" if hard else "sponge")


def trained_theta(ctrl: ControllerLike) -> Any:
    """The θ the controller's state holds (after a run): the mean of both arms' θ (1-D)."""
    st = ctrl.layout.state.unpack(ctrl.state)  # type: ignore[attr-defined]
    return 0.5 * (np.asarray(st["theta1"], dtype=float) + np.asarray(st["theta2"], dtype=float))
