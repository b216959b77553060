"""The one list of generated artefacts: which CasADi function or template makes which file.

The generator (:mod:`modelgen.export.generate`) and the tests both walk these lists, so a file
cannot be added to ``generated/`` without being listed here. A build may hold a subset of the
methods (``render_tree(cfg, methods=...)``): :func:`selected_functions` says which CasADi
functions such a build emits.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import casadi as ca

from modelgen.config import SceneConfig
from modelgen.cycle_layout import METHODS
from modelgen.robots import ArmModel
from modelgen.symbolic.cycle import (
    build_joint_function,
    build_law_function,
    build_object_function,
)
from modelgen.symbolic.kinematics import build_fk_function

Arms = tuple[ArmModel, ArmModel]


def _always(cfg: SceneConfig, arms: Arms) -> bool:
    return True


def _arms_differ(cfg: SceneConfig, arms: Arms) -> bool:
    """Arm 2 needs its own joint stage only when its number of joints differs from arm 1's."""
    return arms[0].n != arms[1].n


@dataclass(frozen=True)
class CasadiFunction:
    """One CasADi function emitted into ``nnvsic_casadi.c`` under the C symbol ``name``.

    Attributes
    ----------
    name
        C symbol.
    role
        What it computes, one line (copied into the generated header).
    build
        Builds the CasADi Function of a scene.
    method
        The method whose law it is (emitted only in builds holding that method), or None
        for a function every build needs.
    needed
        Whether a scene needs it at all (``nnvsic_joint_arm2`` only for arms of different
        sizes; otherwise arm 2 runs ``nnvsic_joint_arm1``).
    """

    name: str
    role: str
    build: Callable[[SceneConfig, Arms], ca.Function]
    method: str | None = None
    needed: Callable[[SceneConfig, Arms], bool] = _always


@dataclass(frozen=True)
class Artefact:
    """One generated file.

    Attributes
    ----------
    path
        File name inside the output folder.
    source
        ``"casadi"`` for CasADi's code generator, ``"casadi-f32"`` for its single-precision
        variant, else the template's file name in ``templates/``.
    role
        What the file holds, one line.
    """

    path: str
    source: str
    role: str


def _law(method: str) -> CasadiFunction:
    return CasadiFunction(
        f"nnvsic_law_{method}",
        f"law stage of the {method.upper()} method for one arm (docs/cycle.md §6): (e, de, df, "
        "contact, theta, phi, k, params) -> (e_next, de_next, diag_e, K, Fhat, theta_next, "
        "phi_next, k_next, lyap)",
        lambda cfg, arms: build_law_function(cfg, arms, method), method=method)


CASADI_FUNCTIONS: tuple[CasadiFunction, ...] = (
    CasadiFunction("nnvsic_fk_arm1", "pose p[3], R[3x3] and Jacobian J[6xn] of tool 1 in {W}",
                   lambda cfg, arms: build_fk_function(arms[0], "nnvsic_fk_arm1")),
    CasadiFunction("nnvsic_fk_arm2", "pose p[3], R[3x3] and Jacobian J[6xn] of tool 2 in {W}",
                   lambda cfg, arms: build_fk_function(arms[1], "nnvsic_fk_arm2")),
    CasadiFunction("nnvsic_object",
                   "object stage (docs/cycle.md §2-5): force split, external wrench, HIC, tool "
                   "references, force errors and contact of both arms",
                   build_object_function),
    *(_law(m) for m in METHODS),
    CasadiFunction("nnvsic_joint_arm1",
                   "joint stage of arm 1 (docs/cycle.md §7-8): commanded tool point and one "
                   "damped least-squares step; also arm 2's when both have as many joints, "
                   "and the retreat's",
                   lambda cfg, arms: build_joint_function(cfg, arms, 1)),
    CasadiFunction("nnvsic_joint_arm2", "joint stage of arm 2 (arms of different sizes only)",
                   lambda cfg, arms: build_joint_function(cfg, arms, 2), needed=_arms_differ),
)
"""Every CasADi function a build may emit, in the order they are emitted (one pass)."""


def selected_functions(cfg: SceneConfig, arms: Arms,
                       methods: Sequence[str]) -> tuple[CasadiFunction, ...]:
    """The functions of :data:`CASADI_FUNCTIONS` that a build of ``methods`` emits."""
    return tuple(f for f in CASADI_FUNCTIONS
                 if (f.method is None or f.method in methods) and f.needed(cfg, arms))


CASADI_SOURCE = "nnvsic_casadi.c"
CASADI_SOURCE_F32 = "nnvsic_casadi_f32.c"
CASADI_HEADER = "nnvsic_casadi.h"

ARTEFACTS: tuple[Artefact, ...] = (
    Artefact(CASADI_SOURCE, "casadi", "C code of every function in CASADI_FUNCTIONS"),
    Artefact(CASADI_SOURCE_F32, "casadi-f32",
             "the same code in single precision (float literals and math), for float32 builds"),
    Artefact(CASADI_HEADER, "casadi", "prototypes of the CasADi functions"),
    Artefact("nnvsic_model.h", "nnvsic_model.h.j2",
             "dimensions, work-vector sizes, stage arguments, methods of the build, model "
             "name and digest, as macros"),
    Artefact("nnvsic_params.c", "nnvsic_params.c.j2",
             "nnvsic_default_params: every parameter of the config, for nnvsic_init"),
    Artefact("nnvsic_generated.mk", "nnvsic_generated.mk.j2",
             "generated sources and headers, for the runtime's Makefile"),
    Artefact("example_main.c", "example_main.c.j2",
             "example firmware main: a control loop around nnvsic_step; not in the library"),
)
"""Every file of ``generated/``."""
