"""The one list of generated artefacts: which CasADi function or template makes which file.

The generator (:mod:`modelgen.export.generate`) and the tests both walk these lists, so a file
cannot be added to ``generated/`` without being listed here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca

from modelgen.robots import ArmModel
from modelgen.symbolic.kinematics import build_fk_function


@dataclass(frozen=True)
class CasadiFunction:
    """One CasADi function emitted into ``nnvsic_casadi.c`` under the C symbol ``name``."""

    name: str
    role: str
    build: Callable[[tuple[ArmModel, ArmModel]], ca.Function]


@dataclass(frozen=True)
class Artefact:
    """One generated file.

    Attributes
    ----------
    path
        File name inside the output folder.
    source
        ``"casadi"`` for CasADi's code generator, else the template's file name in
        ``templates/``.
    role
        What the file holds, one line.
    """

    path: str
    source: str
    role: str


CASADI_FUNCTIONS: tuple[CasadiFunction, ...] = (
    CasadiFunction("nnvsic_fk_arm1", "pose p[3], R[3x3] and Jacobian J[6xn] of tool 1 in {W}",
                   lambda arms: build_fk_function(arms[0], "nnvsic_fk_arm1")),
    CasadiFunction("nnvsic_fk_arm2", "pose p[3], R[3x3] and Jacobian J[6xn] of tool 2 in {W}",
                   lambda arms: build_fk_function(arms[1], "nnvsic_fk_arm2")),
)
"""Every CasADi function of the export, in the order they are emitted (one pass)."""

CASADI_SOURCE = "nnvsic_casadi.c"
CASADI_HEADER = "nnvsic_casadi.h"

ARTEFACTS: tuple[Artefact, ...] = (
    Artefact(CASADI_SOURCE, "casadi", "C code of every function in CASADI_FUNCTIONS"),
    Artefact(CASADI_HEADER, "casadi", "prototypes of the CasADi functions"),
    Artefact("nnvsic_model.h", "nnvsic_model.h.j2",
             "dimensions, work-vector sizes, model name and digest, as macros"),
    Artefact("nnvsic_generated.mk", "nnvsic_generated.mk.j2",
             "generated sources and headers, for the runtime's Makefile"),
)
"""Every file of ``generated/``."""
