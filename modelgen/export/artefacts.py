"""The one list of generated artefacts: which CasADi function or template makes which file.

The generator (:mod:`modelgen.export.generate`) and the tests both walk these lists, so a file
cannot be added to ``generated/`` without being listed here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca

from modelgen.config import SceneConfig
from modelgen.cycle_layout import METHODS
from modelgen.robots import ArmModel
from modelgen.symbolic.cycle import build_cycle_function, build_ik_function
from modelgen.symbolic.grasp import build_grasp_split
from modelgen.symbolic.kinematics import build_fk_function
from modelgen.symbolic.wnn import build_wnn

Arms = tuple[ArmModel, ArmModel]


@dataclass(frozen=True)
class CasadiFunction:
    """One CasADi function emitted into ``nnvsic_casadi.c`` under the C symbol ``name``."""

    name: str
    role: str
    build: Callable[[SceneConfig, Arms], ca.Function]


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


def _cycle(method: str) -> CasadiFunction:
    return CasadiFunction(
        f"nnvsic_cycle_{method}",
        f"one control cycle with the {method.upper()} law: (q1, q2, F1, F2, xod, dxod, ddxod, "
        "state, params) -> (q_cmd1, q_cmd2, state_next, diag)",
        lambda cfg, arms: build_cycle_function(cfg, arms, method))


CASADI_FUNCTIONS: tuple[CasadiFunction, ...] = (
    CasadiFunction("nnvsic_fk_arm1", "pose p[3], R[3x3] and Jacobian J[6xn] of tool 1 in {W}",
                   lambda cfg, arms: build_fk_function(arms[0], "nnvsic_fk_arm1")),
    CasadiFunction("nnvsic_fk_arm2", "pose p[3], R[3x3] and Jacobian J[6xn] of tool 2 in {W}",
                   lambda cfg, arms: build_fk_function(arms[1], "nnvsic_fk_arm2")),
    CasadiFunction("nnvsic_grasp_split",
                   "grasp matrix, weighted pseudo-inverse and force split: (l1, l2, F1, F2) "
                   "-> (G[6x12], Gpinv[12x6], fM[12], fI[12], Fnet[6])",
                   lambda cfg, arms: build_grasp_split(cfg.split.weighting)),
    CasadiFunction("nnvsic_wnn", "wavelet network and its gradient: (X[2], theta) -> (F, Gamma)",
                   lambda cfg, arms: build_wnn(cfg.nnvsic.n_nodes, 2, cfg.nnvsic.wavelet)),
    *(_cycle(m) for m in METHODS),
    CasadiFunction("nnvsic_ik_arm1", "joint-command step of arm 1 towards a pose: (q, p_cmd, "
                   "R_cmd[9], params) -> q_cmd (the runtime's retreat)",
                   lambda cfg, arms: build_ik_function(cfg, arms, 1)),
    CasadiFunction("nnvsic_ik_arm2", "joint-command step of arm 2 towards a pose",
                   lambda cfg, arms: build_ik_function(cfg, arms, 2)),
)
"""Every CasADi function of the export, in the order they are emitted (one pass)."""

CASADI_SOURCE = "nnvsic_casadi.c"
CASADI_SOURCE_F32 = "nnvsic_casadi_f32.c"
CASADI_HEADER = "nnvsic_casadi.h"

ARTEFACTS: tuple[Artefact, ...] = (
    Artefact(CASADI_SOURCE, "casadi", "C code of every function in CASADI_FUNCTIONS"),
    Artefact(CASADI_SOURCE_F32, "casadi-f32",
             "the same code in single precision (float literals and math), for float32 builds"),
    Artefact(CASADI_HEADER, "casadi", "prototypes of the CasADi functions"),
    Artefact("nnvsic_model.h", "nnvsic_model.h.j2",
             "dimensions, work-vector sizes, model name and digest, as macros"),
    Artefact("nnvsic_params.c", "nnvsic_params.c.j2",
             "nnvsic_default_params: every parameter of the config, for nnvsic_init"),
    Artefact("nnvsic_generated.mk", "nnvsic_generated.mk.j2",
             "generated sources and headers, for the runtime's Makefile"),
    Artefact("example_main.c", "example_main.c.j2",
             "example firmware main: a control loop around nnvsic_step; not in the library"),
)
"""Every file of ``generated/``."""
