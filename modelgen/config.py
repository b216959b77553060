"""Scene configuration: one TOML file for both arms, the object estimate and every gain.

The schema is the set of dataclasses below; each field carries its unit and meaning in its
metadata, and the loader checks every key against it, so an unknown key, a wrong type or a
value out of range fails with one line that names the file, the table and the field.

URDF sources (``urdf = ...`` in an arm table):

- ``"package:NAME.urdf"``: a URDF shipped with modelgen (``modelgen/data/urdf/``);
- ``"example-robot-data:ROBOT_description/urdf/FILE.urdf"``: a URDF of the PyPI package
  ``example-robot-data`` (found with ``importlib.metadata``, no loader needed);
- anything else: a file path, relative to the config file's folder when not absolute.

Names and numbers that reach the generated C, Makefile and comments are checked here, at the
config boundary (docs/choices.md, "Hostile input"):

- the scene ``name``: 1 to 64 ASCII letters, digits, spaces and ``_ . + -``, starting with a
  letter or a digit; the file names of the config and of the URDFs: 1 to 128 ASCII letters,
  digits, spaces and ``_ . + -``; the ``tool_frame``, the names of ``locked_joints`` and of
  every actuated URDF joint: 1 to 128 ASCII letters, digits and ``_ . : / + -``; an object
  ``label``: 1 to 64 ASCII letters, digits, spaces and ``_ . + - ( ) , /``. No quote,
  backslash, ``*``, ``$``, newline or non-ASCII character can reach a C string, a comment or
  a Makefile;
- every real number is finite and at most 1e9 in magnitude (``MAX_MAGNITUDE``: squared, it
  still fits a float32), unless its field states a smaller bound; an integer fits a 32-bit
  C int.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.metadata
import inspect
import math
import re
import tomllib
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from modelgen.errors import ConfigError
from modelgen.param_ranges import (
    INT32_MAX,  # the largest integer field: int32_t in C
    config_bounds,
)
from modelgen.param_ranges import MAX_MAGNITUDE as _MAX_MAGNITUDE

DATA_DIR = Path(__file__).resolve().parent / "data"
"""Folder of the data shipped with the package (URDFs, configs)."""

DEFAULT_CONFIG = DATA_DIR / "configs" / "default.toml"
"""The default scene: two 9-DOF arms 1.2 m apart, the paper's box."""

HALF_PI = math.pi / 2.0

MAX_MAGNITUDE = _MAX_MAGNITUDE
"""Largest magnitude of any number of a config or an object file (a field may bound it more).

It keeps every product the cycle forms of two values finite in single precision (float32
reaches 3.4e38), so no accepted value makes each cycle return NNVSIC_E_EVAL."""

PUSH_KINDS = ("z", "squeeze", "twist")
"""The kinds of push an object file's row may name (``modelgen.sim.world.PUSH_KINDS``, the same
tuple: a test holds them equal; the config sits below the simulator and cannot import it)."""


_TEXT_RULES: dict[str, tuple[re.Pattern[str], str]] = {
    "scene": (re.compile(r"[A-Za-z0-9][A-Za-z0-9 _.+-]{0,63}\Z"),
              "1 to 64 ASCII letters, digits, spaces and _ . + -, starting with a letter or a "
              "digit"),
    "file": (re.compile(r"[A-Za-z0-9_][A-Za-z0-9 _.+-]{0,127}\Z"),
             "1 to 128 ASCII letters, digits, spaces and _ . + -"),
    "name": (re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.:/+-]{0,127}\Z"),
             "1 to 128 ASCII letters, digits and _ . : / + -"),
    "label": (re.compile(r"[A-Za-z0-9][A-Za-z0-9 _.+(),/-]{0,63}\Z"),
              "1 to 64 ASCII letters, digits, spaces and _ . + - ( ) , /"),
}
"""The kinds of text that reach generated files: pattern and its rule in words."""


def shown(text: str) -> str:
    """``text`` quoted and escaped for a one-line message (newlines, quotes, non-ASCII)."""
    return ascii(text)


def _key(key: str) -> str:
    """A TOML key for a message: as it is when printable ASCII, else :func:`shown`."""
    return key if key.isascii() and key.isprintable() else shown(key)


def check_text(text: str, kind: str, where: str) -> str:
    """``text`` when it is a safe ``kind`` of text (see the module docstring), else an error.

    Parameters
    ----------
    text
        The string from a config, an object file, a URDF or a file name.
    kind
        ``"scene"``, ``"file"``, ``"name"`` or ``"label"`` (:data:`_TEXT_RULES`).
    where
        What the text is, for the message (``"x.toml [scene] name"``).

    Raises
    ------
    ConfigError
        One line that shows the text escaped and states the rule.
    """
    pattern, rule = _TEXT_RULES[kind]
    if not pattern.match(text):
        raise ConfigError(f"{where}: {shown(text)} is refused: it must be {rule} (it is "
                          "written into generated C, comments or Makefiles)")
    return text


def _f(doc: str, unit: str = "", default: Any = dataclasses.MISSING, **meta: Any) -> Any:
    """Declare a config field with its documentation, unit and checks (``min``, ``len``...).

    ``param="NAME"`` names the runtime parameter the field sets: its bounds (``min``, ``max``,
    or the allowed ``values``) then come from :data:`modelgen.param_ranges.RANGES`, the table
    the C checks are generated from, so the schema accepts exactly what the runtime accepts.
    """
    if "param" in meta:
        meta = {**config_bounds(meta["param"]), **meta}
    md = {"doc": doc, "unit": unit, **meta}
    if isinstance(default, list | dict):
        value = default
        return field(default_factory=lambda: type(value)(value), metadata=md)
    return field(default=default, metadata=md)


@dataclass(frozen=True)
class Placement:
    """A rigid placement: translation ``xyz`` (m), then roll-pitch-yaw ``rpy`` (rad)."""

    xyz: tuple[float, ...] = _f("translation", "m", (0.0, 0.0, 0.0), len=3)
    rpy: tuple[float, ...] = _f("roll, pitch, yaw; R = Rz(yaw) Ry(pitch) Rx(roll)", "rad",
                                (0.0, 0.0, 0.0), len=3)
    frame: str = _f("only in ft_frame: a frame of the URDF that xyz and rpy are relative to "
                    "(it must be fixed to the tool frame's link); empty: the tool frame T_i",
                    "", "")


@dataclass(frozen=True)
class SceneSection:
    """Global settings of the scene."""

    name: str = _f("name of the scene, written into the generated stamp and the C string "
                   "NNVSIC_MODEL_NAME: 1 to 64 ASCII letters, digits, spaces and _ . + -", "",
                   "default", text="scene")
    dt: float = _f("control period", "s", 0.005, param="scene_dt")
    gravity: float = _f("gravity acceleration along -z of {W}", "m/s^2", 9.81,
                        param="scene_gravity")
    t_ref: float = _f("sample period that the per-sample gains sigma and lambda of Table 2 "
                      "refer to (the paper's 5 ms)", "s", 0.005, param="scene_t_ref")


@dataclass(frozen=True)
class ArmSection:
    """One arm: its URDF, tool frame, placement in {W}, rest posture and locked joints."""

    urdf: str = _f("URDF source: 'package:F', 'example-robot-data:PATH' or a file path")
    tool_frame: str = _f("frame of the URDF at which the tool point T_i sits", text="name")
    base: Placement = _f("placement of the URDF root in {W}")
    q_rest: tuple[float, ...] = _f(
        "rest posture: one value per actuated joint, in Pinocchio's depth-first order of the "
        "URDF tree (not always the file's order; `nnvsic poses` and `nnvsic rest-pose` print "
        "the joint names in this order); empty: `nnvsic rest-pose` solves it, every other "
        "command refuses the config", "rad|m", [])
    tool_offset: Placement = _f("offset of the tool point T_i from tool_frame", "",
                                Placement())
    locked_joints: dict[str, float] = _f(
        "joints held fixed at the given value and removed from q (grippers)", "rad|m", {})
    ft_frame: Placement = _f("placement of the F/T sensor frame S_i in the tool frame T_i; or "
                             "the name of a URDF frame (\"wrist_ft_link\"), or a table "
                             "{ frame = \"NAME\", xyz, rpy }: that placement in the named "
                             "frame", "", Placement())
    ft_sign: float = _f("+1: the sensor reports the wrench the robot exerts on the object; "
                        "-1: the wrench the object exerts on the robot (no other value: the C "
                        "runtime refuses it)", "", 1.0, param="sensor.sign")
    ft_payload_mass: float = _f("mass of the tool or payload beyond the F/T sensor, whose "
                                "weight the front-end takes off every reading ([ft])", "kg",
                                0.0, param="sensor.payload_mass")
    ft_payload_com: tuple[float, ...] = _f("centre of mass of that payload in the sensor frame "
                                           "S_i", "m", [0.0, 0.0, 0.0], len=3,
                                           param="sensor.payload_com")


@dataclass(frozen=True)
class ObjectSection:
    """What the controller believes about the grasped object (the estimate, not the truth)."""

    width_estimate: float = _f("estimated width along the squeeze axis y_O", "m", 0.22,
                               min=1e-3, max=2.0)
    mass_estimate: float = _f("estimated mass, for the gravity wrench F_G", "kg", 0.3,
                              param="object_mass_estimate")
    pose0: tuple[float, ...] = _f("initial object pose x_o(0) = [p; rpy] in {W}", "m|rad",
                                  [0.0, 0.0, 0.885, 0.0, 0.0, 0.0], len=6, param="x_o0")
    grasp1_rpy: tuple[float, ...] = _f("R_1: tool 1 orientation in {O}", "rad",
                                       [-HALF_PI, 0.0, 0.0], len=3)
    grasp2_rpy: tuple[float, ...] = _f("R_2: tool 2 orientation in {O}", "rad",
                                       [HALF_PI, 0.0, 0.0], len=3)


@dataclass(frozen=True)
class SplitSection:
    """Force decomposition (Eq. 10-14) and the external wrench estimate f_e."""

    weighting: str = _f("weighting A of the pseudo-inverse G+ = A G^T (G A G^T)^-1: the "
                        "paper's blockdiag(Delta, Delta) or the identity (Moore-Penrose)", "",
                        "paper", choices=("paper", "moore_penrose"))
    fe_deadband_force: float = _f("dead band on each force component of f_e", "N", 2.0,
                                  param="split_fe_deadband_force")
    fe_deadband_torque: float = _f("dead band on each torque component of f_e", "N m", 0.2,
                                   param="split_fe_deadband_torque")
    fe_accel: bool = _f("add m xdd_od to f_e (the object's inertia along the desired motion)",
                        "", False)


@dataclass(frozen=True)
class HicSection:
    """Object-level hybrid impedance (Eq. 19-21), diagonal per axis of x_o = [p; rpy]."""

    M: tuple[float, ...] = _f("virtual inertia per axis", "kg|kg m^2", [300.0] * 6, len=6,
                              param="hic_M")
    B: tuple[float, ...] = _f("virtual damping per axis", "N s/m|N m s", [500.0] * 6, len=6,
                              param="hic_B")
    K: tuple[float, ...] = _f("virtual stiffness per axis", "N/m|N m", [700.0] * 6, len=6,
                              param="hic_K")
    mu_x: float = _f("position-mode selector (1 free space, 0 force mode)", "", 1.0,
                     param="hic_mu_x")
    mu_f: float = _f("force-mode selector (0 free space, 1 force mode)", "", 0.0, param="hic_mu_f")
    f_ed: tuple[float, ...] = _f("desired external wrench in force mode", "N|N m", [0.0] * 6,
                                 len=6, param="hic_f_ed")


@dataclass(frozen=True)
class ForceSection:
    """Desired internal (squeeze) force."""

    f_d: float = _f("desired internal force along the grasp normals (40 hard, 15 soft)", "N",
                    40.0, param="force_f_d")
    f_contact: float = _f("normal force above which a tool counts as in contact (gates the "
                          "adaptation of the laws that ask for it)", "N", 1.0,
                          param="force_f_contact")
    e_max: float = _f("bound on each component of the manipulator-level offset e_i", "m", 0.1,
                      param="force_e_max")
    tangential_K: float = _f("stiffness of the manipulator-level impedance on the tangential "
                             "axes (x, z of {O}) for every method: it keeps the grasp from "
                             "turning the object (docs/paper.md)", "N/m", 4000.0,
                             param="force_tangential_K")


@dataclass(frozen=True)
class CicSection:
    """Method 1, constant impedance (Table 2)."""

    M: float = _f("impedance inertia", "kg", 200.0, param="cic_M")
    B: float = _f("impedance damping", "N s/m", 3000.0, param="cic_B")
    K: float = _f("impedance stiffness", "N/m", 0.0, param="cic_K")


@dataclass(frozen=True)
class VdicSection:
    """Method 2, variable damping impedance (Table 2)."""

    M: float = _f("impedance inertia", "kg", 200.0, param="vdic_M")
    B: float = _f("impedance damping", "N s/m", 3500.0, param="vdic_B")
    sigma: float = _f("update rate of the adaptive term Phi (per t_ref sample)", "", 0.08,
                      param="vdic_sigma")
    phi_max: float = _f("bound on |Phi|", "m/s", 0.02, param="vdic_phi_max")
    time_base: str = _f("time base of sigma: 'impedance': per impedance time constant M/B "
                        "(Phi' = sigma df / M; stable for sigma < 1, our default); 'sample': "
                        "per t_ref sample (Phi' = sigma df / (B t_ref); stable only for "
                        "B > M sigma / t_ref, without servo lag)", "", "impedance",
                        choices=("impedance", "sample"))
    hold_without_contact: bool = _f("hold Phi while the tool is not in contact (our reading; "
                                    "false is the law as printed, which winds up)", "", True)


@dataclass(frozen=True)
class VsicSection:
    """Method 3, variable stiffness impedance from force feedback (Table 2)."""

    M: float = _f("impedance inertia", "kg", 200.0, param="vsic_M")
    B: float = _f("impedance damping", "N s/m", 3300.0, param="vsic_B")
    lam: float = _f("stiffness update rate lambda (per t_ref sample)", "1/m", 0.05,
                    param="vsic_lam")
    K0: float = _f("initial stiffness", "N/m", 0.0, param="vsic_K0")
    K_max: float = _f("upper bound of the stiffness", "N/m", 20000.0, param="vsic_K_max")
    law: str = _f("'target': M e'' + B e' + K (e - depth) = -f with K_k = K_k-1 + lambda df, "
                  "the arm a spring of stiffness K towards a target behind the surface, stiffer "
                  "to push harder (our default); 'descent': M e'' + B e' + K e = df with "
                  "K_k = K_k-1 - lambda df (K stays near 0); 'printed': the same with "
                  "K_k = K_k-1 + lambda df (the design's reading, stalls)", "",
                  "target", choices=("target", "descent", "printed"))
    depth: float = _f("depth of the target of law 'target' behind the estimated surface, "
                      "along the inward normal", "m", 0.1, param="vsic_depth")
    hold_without_contact: bool = _f("hold K while the tool is not in contact (law 'target' "
                                    "needs K to grow before contact)", "", False)


@dataclass(frozen=True)
class NnvsicSection:
    """Manipulator-level NNVSIC with its wavelet neural network (Table 2)."""

    M: float = _f("impedance inertia", "kg", 200.0, param="nnvsic_M")
    B: float = _f("impedance damping", "N s/m", 4600.0, param="nnvsic_B")
    beta1: float = _f("leakage gain beta_1 of the update law", "1/s", 0.25, param="nnvsic_beta1")
    beta2: float = _f("force-error gain beta_2 of the update law", "", 1.2, param="nnvsic_beta2")
    n_nodes: int = _f("number of wavelet nodes n", "", 8, min=1, max=64)
    w0: float = _f("initial output weights W(0)", "N", 10.0, param="nnvsic_theta0:w")
    wavelet: str = _f("mother wavelet of the nodes", "", "mexican_hat",
                      choices=("mexican_hat", "morlet"))
    law: str = _f("'descent': theta' = G e' - beta1 (theta - theta0) - beta2 G df, projected "
                  "(our default); 'paper_exact': theta' = G e' - beta1 theta + beta2 G df, "
                  "Eq. 28 as printed, no projection", "", "descent",
                  choices=("descent", "paper_exact"))
    inv_mass: bool = _f("scale the G e' term by 1/M (the stability proof's form)", "", False)
    rate_c: float = _f("adaptation rate of the centres c: multiplies their rows of the "
                       "update (Eq. 28 is 1; law = 'paper_exact' uses 1)", "", 0.001,
                       param="nnvsic_rate_c")
    rate_b: float = _f("adaptation rate of the widths b (paper_exact: 1)", "", 0.001,
                       param="nnvsic_rate_b")
    rate_w: float = _f("adaptation rate of the weights W (paper_exact: 1)", "", 0.1,
                       param="nnvsic_rate_w")
    hold_without_contact: bool = _f("hold theta while the tool is not in contact", "", False)
    error_term: str = _f("what the Gamma term of the update multiplies: 'rate' e' (Eq. 28 and "
                         "the proof, our default) or 'offset' e (the text after Eq. 27 prints "
                         "Gamma^T e-hat)", "", "rate", choices=("rate", "offset"))
    output: str = _f("what the WNN's output is: 'force' F-hat = K(t) e, the law's term "
                     "(Eq. 28, our default), or 'stiffness' K(t) itself, the term K(t) e "
                     "(Section 5: 'the output of the NN was the stiffness')", "", "force",
                     choices=("force", "stiffness"))
    e_scale: float = _f("e_s: input X_1 = e / e_s", "m", 0.05, param="nnvsic_e_scale")
    f_scale: float = _f("f_s: input X_2 = df / f_s", "N", 40.0, param="nnvsic_f_scale")
    b0: float = _f("initial widths b of every node", "", 1.0, param="nnvsic_theta0:b")
    c_span: float = _f("initial centres on the grid [-c_span, c_span]^2 (see docs/cycle.md)",
                       "", 1.0, min=0.0)
    b_min: float = _f("projection: lower bound of the widths b", "", 0.05, param="nnvsic_b_min")
    w_max: float = _f("projection: bound on |W|", "N", 1000.0, param="nnvsic_w_max")
    c_max: float = _f("projection: bound on |c| (normalised input range)", "", 2.0,
                      param="nnvsic_c_max")
    k_eps: float = _f("guard of the reported stiffness K = F e / (e^2 + k_eps^2)", "m", 1e-3,
                      param="nnvsic_k_eps")


@dataclass(frozen=True)
class IkSection:
    """Joint command: one damped least-squares step with a null-space posture term."""

    damping: float = _f("lambda of J^T (J J^T + lambda^2 I)^-1", "", 0.05, param="ik_damping")
    gain: float = _f("fraction of the pose error removed per cycle", "", 1.0, param="ik_gain")
    k_null: float = _f("null-space pull towards q_rest per cycle", "", 0.05, param="ik_k_null")
    q_margin: float = _f("commands stay this far inside the joint limits", "rad|m", 0.02,
                         min=0.0)


@dataclass(frozen=True)
class SafetySection:
    """Runtime safety layer: input ranges, force limit and retreat, command limits, watchdog."""

    q_fault_margin: float = _f("a measured joint beyond its limit by more than this is a fault",
                               "rad|m", 0.05, param="safety.q_fault_margin")
    force_range: float = _f("a sensor force component beyond this is a fault", "N", 500.0,
                            param="safety.force_range")
    torque_range: float = _f("a sensor torque component beyond this is a fault", "N m", 50.0,
                             param="safety.torque_range")
    f_internal_max: float = _f("internal force f_I above this latches a fault and a retreat",
                               "N", 150.0, param="safety.f_internal_max")
    retreat_speed: float = _f("speed of the retreat along the grasp normals", "m/s", 0.02,
                              param="safety.retreat_speed")
    retreat_distance: float = _f("length of the retreat", "m", 0.05,
                                 param="safety.retreat_distance")
    qd_max: float = _f("largest joint command speed: the increment per cycle is at most "
                       "qd_max dt, whatever dt is (it replaces the per-cycle dq_max)",
                       "rad/s|m/s", 4.0, param="safety.qd_max")
    v_tool_max: float = _f("largest tool-point speed of the command", "m/s", 0.5,
                           param="safety.v_tool_max")
    track_warn: float = _f("a measured tool point farther than this from its commanded point "
                           "for track_time gives the warning NNVSIC_W_TRACKING (0: off)", "m",
                           0.03, param="safety.track_warn")
    track_time: float = _f("how long the tool point must stay off by more than track_warn, "
                           "without a break, before NNVSIC_W_TRACKING (longer than the "
                           "approach from the rest pose takes; 0: at once)", "s", 0.5,
                           param="safety.track_time")
    stale_cycles: int = _f("a sensor sequence number that does not advance for this many "
                           "cycles is a fault", "", 10, param="safety.stale_cycles")


@dataclass(frozen=True)
class FtSection:
    """F/T front-end of the runtime, for both sensors (docs/runtime.md, "F/T front-end").

    Per reading, in the sensor frame: the payload's weight (``ft_payload_mass``,
    ``ft_payload_com`` of each arm) comes off, then the tare bias, then a first-order low-pass.
    """

    tare_cycles: int = _f("length of a tare window: the bias is the mean of this many "
                          "gravity-compensated readings (0: no tare)", "cycles", 40,
                          param="ft.tare_cycles")
    tare_at_reset: bool = _f("every reset asks for a tare window at rest, in IDLE (it starts "
                             "once the command stands; the rest pose is out of contact); "
                             "false: the bias stays 0 until a GRASP or nnvsic_tare() takes "
                             "it", "", True)
    cutoff_hz: float = _f("cut-off of the first-order low-pass on each reading (0: off)",
                          "Hz", 0.0, param="ft.cutoff_hz")
    tare_max: float = _f("a tare sample whose force (after the gravity compensation) exceeds "
                         "this is a contact: the window ends and the bias stays (0: no check)",
                         "N", 5.0, param="ft.tare_max")


@dataclass(frozen=True)
class LifecycleSection:
    """The task lifecycle of the runtime (docs/runtime.md, "Lifecycle"): approach, ramps."""

    standoff: float = _f("distance of the tools outside the estimated surface, along the grasp "
                         "normals, where the approach starts and the release ends (the rest "
                         "pose's stand-off, nnvsic rest-pose --standoff)", "m", 0.02,
                         param="lifecycle.standoff")
    approach_speed: float = _f("speed at which the approach closes, and the release opens, "
                               "the stand-off", "m/s", 0.05, param="lifecycle.approach_speed")
    ramp_time: float = _f("time of the f_d ramp up after the approach and down at the "
                          "release (0: a step)", "s", 0.5, param="lifecycle.ramp_time")


@dataclass(frozen=True)
class SceneConfig:
    """A whole, validated scene. ``arms`` holds arm 1 (y < 0) then arm 2 (y > 0)."""

    path: Path
    scene: SceneSection
    arms: tuple[ArmSection, ArmSection]
    urdf_paths: tuple[Path, Path]
    object: ObjectSection
    split: SplitSection
    hic: HicSection
    force: ForceSection
    cic: CicSection
    vdic: VdicSection
    vsic: VsicSection
    nnvsic: NnvsicSection
    ik: IkSection
    safety: SafetySection
    ft: FtSection
    lifecycle: LifecycleSection
    digest: str
    """sha256 of the config file bytes and of both URDFs' bytes (hex)."""


@dataclass(frozen=True)
class ObjectTable:
    """A true object for the simulator, ``[objects.NAME]`` of an object file (``--object-file``).

    The object's frame {O} is the scene's: y_O is the squeeze axis. The values that the
    controller is told (width and mass estimate, f_d) are the scene's unless the table states
    them; the simulator then says so in one line.
    """

    size: tuple[float, ...] = _f("true extent along x_O, y_O (the width, along the squeeze "
                                 "axis) and z_O; a sphere's diameter is size[1]", "m", len=3,
                                 min=1e-3)
    stiffness: float = _f("k_e: stiffness of each contact along its normal", "N/m", min=1e-6)
    mass: float = _f("true mass", "kg", min=1e-6)
    label: str = _f("name in tables and figures (default: NAME)", "", "", text="label")
    shape: str = _f("'box' (solid-box inertia, rectangular faces) or 'sphere' (thin shell, "
                    "round contact patches)", "", "box", choices=("box", "sphere"))
    damping_ratio: float = _f("zeta_n of the normal contact: damping c_n = zeta_n sqrt(2 k_e m)",
                              "", 0.1, min=0.0)
    friction: float = _f("Coulomb friction coefficient mu of the grip", "", 0.6, min=0.0)
    width_amplitude: float = _f("amplitude A of a breathing width w(t) = size[1] + A sin(2 pi "
                                "t / width_period) (a balloon)", "m", 0.0, min=0.0)
    width_period: float = _f("period of the breathing", "s", 20.0, min=1e-3)
    f_d: float | None = _f("desired internal force for this object (default: the scene's "
                           "[force] f_d)", "N", None, min=0.0)
    width_estimate: float | None = _f("width told to the controller (default: the scene's "
                                      "[object] width_estimate)", "m", None, min=1e-3)
    mass_estimate: float | None = _f("mass told to the controller (default: the scene's "
                                     "[object] mass_estimate)", "kg", None, min=0.0)
    pushes: tuple[tuple[float | str, ...], ...] = _f(
        "pushes on the object: [t0 (s), duration (s), peak (N)] each, profile F sin^2, a force "
        "along Z of {W}; an optional fourth entry, the kind, \"z\" (that), \"squeeze\" (a force "
        "along +y_O, the squeeze axis, from arm 1 towards arm 2) or \"twist\" (a torque in N m "
        "about +y_O, the grasp normal); default: the hard objects' of the campaign, [] for none",
        "s, s, N (N m)", [[35.0, 2.0, -20.0], [53.0, 2.0, 20.0]], rows=3,
        row_names=("t0", "duration", "force"), row_kinds=PUSH_KINDS)


OBJECT_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]{0,63}\Z")
"""What the NAME of ``[objects.NAME]`` may be."""


def load_object_file(path: str | Path) -> dict[str, ObjectTable]:
    """Read an object file: one or more ``[objects.NAME]`` tables (:class:`ObjectTable`).

    Raises
    ------
    ConfigError
        With one line naming the file, the table and the field when anything is wrong.
    """
    p = Path(path)
    label = p.name if p.name.isprintable() else shown(p.name)
    try:
        raw = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise ConfigError(f"object file not found: {p}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read object file {p}: {exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: malformed TOML: {exc}") from exc
    for key in raw:
        if key != "objects":
            raise ConfigError(f"{label}: unknown table [{_key(key)}] (an object file holds "
                              "[objects.NAME] tables)")
    objects = raw.get("objects", {})
    if not isinstance(objects, dict) or not objects:
        raise ConfigError(f"{label}: no [objects.NAME] table")
    out: dict[str, ObjectTable] = {}
    for name, table in objects.items():
        if not OBJECT_NAME.match(name):
            raise ConfigError(f"{label} [objects.{_key(name)}]: a name starts with a letter "
                              "and holds letters, digits, '_' and '-'")
        if not isinstance(table, dict):
            raise ConfigError(f"{label}: 'objects.{name}' must be a table [objects.{name}]")
        out[name] = _load_table(ObjectTable, table, f"{label} [objects.{name}]")
    return out


SECTIONS: dict[str, type] = {
    "scene": SceneSection,
    "arm1": ArmSection,
    "arm2": ArmSection,
    "object": ObjectSection,
    "split": SplitSection,
    "hic": HicSection,
    "force": ForceSection,
    "cic": CicSection,
    "vdic": VdicSection,
    "vsic": VsicSection,
    "nnvsic": NnvsicSection,
    "ik": IkSection,
    "safety": SafetySection,
    "ft": FtSection,
    "lifecycle": LifecycleSection,
}
"""Every table of a scene config by its TOML name, with the class that reads it (public: the
``--param`` names of :mod:`modelgen.param_names` are ``section.field`` of these)."""

RETIRED_KEYS: dict[tuple[str, str], str] = {
    ("safety", "dq_max"): "was a joint increment per cycle; it is now qd_max, a speed in "
                          "rad/s or m/s (qd_max = dq_max / dt)",
}
"""Keys that were removed, with what replaced them: a config naming one is refused with that
line instead of being read under another meaning."""
_REQUIRED_SECTIONS = ("arm1", "arm2")


def _is_number(v: object) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _check_range(v: float, md: typing.Mapping[str, Any], where: str,
                 magnitude: float = MAX_MAGNITUDE) -> None:
    if not math.isfinite(v):
        raise ConfigError(f"{where}: must be finite, got {v}")
    if "choices" in md and v not in md["choices"]:
        raise ConfigError(f"{where}: must be one of "
                          f"{', '.join(f'{c:g}' for c in md['choices'])}, got {v:g}")
    if "min" in md and v < md["min"]:
        raise ConfigError(f"{where}: must be >= {md['min']}, got {v}")
    if "max" in md and v > md["max"]:
        raise ConfigError(f"{where}: must be <= {md['max']}, got {v}")
    if "values" in md and v not in md["values"]:
        raise ConfigError(f"{where}: must be one of {', '.join(f'{x:g}' for x in md['values'])}, "
                          f"got {v}")
    if abs(v) > magnitude:
        raise ConfigError(f"{where}: must be at most {magnitude:g} in magnitude (every "
                          f"number of a config is), got {v:g}")


def convert_value(value: object, tp: Any, md: typing.Mapping[str, Any], where: str) -> Any:
    """Check one TOML value against a field's annotated type and metadata, and convert it.

    ``tp`` is the field's annotation (``typing.get_type_hints`` of a section class of
    :data:`SECTIONS`), ``md`` its ``dataclasses.field`` metadata, ``where`` the name shown in
    the one-line :class:`ConfigError` (``"[nnvsic] B"``, ``"--param nnvsic.B"``). Used by the
    loader and by :mod:`modelgen.param_names` (``--param``), so both accept the same values.
    """
    if tp is float:
        if not _is_number(value):
            raise ConfigError(f"{where}: expected a number, got {type(value).__name__}")
        v = float(typing.cast(float, value))
        _check_range(v, md, where)
        return v
    if tp is int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise ConfigError(f"{where}: expected an integer, got {type(value).__name__}")
        if not -INT32_MAX - 1 <= value <= INT32_MAX:
            raise ConfigError(f"{where}: must fit a 32-bit C int (at most {INT32_MAX}), "
                              f"got {value}")
        _check_range(float(value), md, where, magnitude=math.inf)
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {type(value).__name__}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {type(value).__name__}")
        if "choices" in md and value not in md["choices"]:
            raise ConfigError(f"{where}: must be one of {', '.join(md['choices'])}, got "
                              f"{shown(value)}")
        if "text" in md and not (value == "" and md["text"] == "label"):
            check_text(value, md["text"], where)
        return value
    if typing.get_origin(tp) in (typing.Union, types.UnionType):  # X | None: None is unset
        inner = [a for a in typing.get_args(tp) if a is not type(None)]
        return convert_value(value, inner[0], md, where)
    if md.get("rows") is not None:  # a list of rows of md["rows"] numbers each
        if not isinstance(value, list) or not all(isinstance(r, list) for r in value):
            raise ConfigError(f"{where}: expected a list of [{', '.join(md['row_names'])}]")
        rows = []
        for k, row in enumerate(value):
            kinds = md.get("row_kinds")
            n = md["rows"]
            kind: tuple[str, ...] = ()
            if kinds and isinstance(row, list) and len(row) == n + 1:
                if not isinstance(row[n], str) or row[n] not in kinds:
                    raise ConfigError(f"{where}[{k}][{n}]: the kind must be one of "
                                      f"{', '.join(kinds)}, got {shown(str(row[n]))}")
                kind, row = (row[n],), row[:n]
            if len(row) != n or not all(_is_number(x) for x in row):
                more = f", optionally then a kind ({', '.join(kinds)})" if kinds else ""
                raise ConfigError(f"{where}[{k}]: expected {n} numbers "
                                  f"[{', '.join(md['row_names'])}]{more}")
            vals = tuple(float(x) for x in row)
            for j, x in enumerate(vals):
                _check_range(x, {}, f"{where}[{k}][{j}]")
            rows.append(vals + kind)
        return tuple(rows)
    if tp is Placement:
        sensor = where.endswith("ft_frame")
        if sensor and isinstance(value, str):  # a frame of the URDF, no offset
            value = {"frame": value}
        if not isinstance(value, dict):
            more = ' or a URDF frame\'s name ("wrist_ft_link")' if sensor else ""
            raise ConfigError(f"{where}: expected a table {{ xyz = [...], rpy = [...] }}{more}")
        if "frame" in value and not sensor:
            raise ConfigError(f"{where}: 'frame' is only for ft_frame")
        if "frame" in value and (not isinstance(value["frame"], str) or not value["frame"]):
            raise ConfigError(f"{where}.frame: expected the name of a frame of the URDF")
        return _load_table(Placement, value, where)
    origin = typing.get_origin(tp)
    if origin is tuple:
        n = md.get("len")
        if _is_number(value) and n is not None:
            value = [value] * n
        if not isinstance(value, list) or not all(_is_number(x) for x in value):
            raise ConfigError(f"{where}: expected a list of numbers")
        if n is not None and len(value) != n:
            raise ConfigError(f"{where}: expected {n} numbers, got {len(value)}")
        out = tuple(float(x) for x in value)
        for i, x in enumerate(out):
            _check_range(x, md, f"{where}[{i}]")
        return out
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: expected a table of name = number")
        res: dict[str, float] = {}
        for k, x in value.items():
            check_text(str(k), "name", f"{where} name")
            if not _is_number(x):
                raise ConfigError(f"{where}.{k}: expected a number, got {type(x).__name__}")
            res[str(k)] = float(x)
            _check_range(res[str(k)], {}, f"{where}.{k}")
        return res
    raise TypeError(f"unsupported config field type {tp!r}")  # pragma: no cover - schema bug


def _load_table(cls: type, table: dict[str, Any], where: str) -> Any:
    """Build the dataclass ``cls`` from a TOML table, rejecting unknown or missing keys."""
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key in table:
        if key not in fields:
            known = ", ".join(fields)
            raise ConfigError(f"{where}: unknown key '{_key(key)}' (known: {known})")
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        sub = f"{where} {name}" if where.endswith("]") else f"{where}.{name}"
        if name in table:
            kwargs[name] = convert_value(table[name], hints[name], f.metadata, sub)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise ConfigError(f"{sub}: missing (required)")
    return cls(**kwargs)


def resolve_urdf(spec: str, base_dir: Path, where: str) -> Path:
    """Turn a URDF source string into an existing file path.

    Parameters
    ----------
    spec
        ``"package:F"``, ``"example-robot-data:PATH"`` or a file path.
    base_dir
        Folder that relative file paths are taken from (the config file's folder).
    where
        Name of the field, for the error message.

    Raises
    ------
    ConfigError
        When the file does not exist or the package is not installed.
    """
    if spec.startswith("package:"):
        path = DATA_DIR / "urdf" / spec.removeprefix("package:")
    elif spec.startswith("example-robot-data:"):
        rel = spec.removeprefix("example-robot-data:")
        try:
            dist = importlib.metadata.distribution("example-robot-data")
        except importlib.metadata.PackageNotFoundError as exc:
            raise ConfigError(f"{where}: package example-robot-data is not installed") from exc
        root = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
        path = root / rel
    else:
        path = Path(spec)
        if not path.is_absolute():
            path = base_dir / path
    if not path.is_file():
        raise ConfigError(f"{where}: URDF file not found: {shown(str(path))}")
    check_text(path.name, "file", f"{where}: file name")
    return path


def parse_config(text: str, path: Path, urdfs: tuple[Path, Path] | None = None) -> SceneConfig:
    """Validate the TOML text of a scene config; ``path`` names it and anchors relative paths.

    ``urdfs``: the two arms' URDF files to use instead of resolving the ``urdf`` fields (a
    Dask worker's copies of the files the client read); the digest covers their bytes.
    """
    label = check_text(path.name, "file", "config file name")
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: malformed TOML: {exc}") from exc
    for key, value in raw.items():
        if key not in SECTIONS:
            raise ConfigError(f"{label}: unknown table [{_key(key)}] (known: "
                              f"{', '.join(SECTIONS)})")
        if not isinstance(value, dict):
            raise ConfigError(f"{label}: '{key}' must be a table [{key}]")
    for key in _REQUIRED_SECTIONS:
        if key not in raw:
            raise ConfigError(f"{label}: missing table [{key}]")
    for (table, key), why in RETIRED_KEYS.items():
        if key in raw.get(table, {}):
            raise ConfigError(f"{label} [{table}] {key}: {why}")
    sections = {k: _load_table(cls, raw.get(k, {}), f"{label} [{k}]")
                for k, cls in SECTIONS.items()}
    if sections["ft"].tare_at_reset and sections["ft"].tare_cycles < 1:
        raise ConfigError(f"{label} [ft] tare_at_reset: needs tare_cycles >= 1 (or set "
                          "tare_at_reset = false)")
    arms = (sections["arm1"], sections["arm2"])
    if urdfs is None:
        urdfs = (resolve_urdf(arms[0].urdf, path.parent, f"{label} [arm1] urdf"),
                 resolve_urdf(arms[1].urdf, path.parent, f"{label} [arm2] urdf"))
    h = hashlib.sha256(text.encode())
    for u in urdfs:
        h.update(u.read_bytes())
    return SceneConfig(
        path=path,
        scene=sections["scene"],
        arms=arms,
        urdf_paths=(urdfs[0], urdfs[1]),
        object=sections["object"],
        split=sections["split"],
        hic=sections["hic"],
        force=sections["force"],
        cic=sections["cic"],
        vdic=sections["vdic"],
        vsic=sections["vsic"],
        nnvsic=sections["nnvsic"],
        ik=sections["ik"],
        safety=sections["safety"],
        ft=sections["ft"],
        lifecycle=sections["lifecycle"],
        digest=h.hexdigest(),
    )


def load_config(path: str | Path | None = None) -> SceneConfig:
    """Read and validate a scene config file (the default scene when ``path`` is None).

    Raises
    ------
    ConfigError
        With one line naming the file and the field when anything is wrong.
    """
    p = DEFAULT_CONFIG if path is None else Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise ConfigError(f"config file not found: {p}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read config file {p}: {exc}") from exc
    return parse_config(text, p.resolve())


def field_docs(cls: type) -> list[tuple[str, str, str, str]]:
    """List ``(name, unit, default, meaning)`` of a config section, for the docs."""
    out = []
    for f in dataclasses.fields(cls):
        if f.default is not dataclasses.MISSING:
            default = repr(f.default)
        elif f.default_factory is not dataclasses.MISSING:
            default = repr(f.default_factory())
        else:
            default = "(required)"
        out.append((f.name, f.metadata.get("unit", ""), default, f.metadata.get("doc", "")))
    return out



def reference_markdown() -> str:
    """The config reference (every table and field, unit, default, meaning) as Markdown.

    ``docs/config.md`` is this text (``make docs`` writes it; a test checks it is current).
    """
    out = ["# Scene config reference", "",
           "Generated from the schema in `modelgen/config.py` by `make docs`; do not edit.", "",
           (__doc__ or "").strip().split("\n\n", 1)[1].strip(), ""]
    tables = [("placement (inline table)", Placement)] + [(f"[{k}]", c)
                                                          for k, c in SECTIONS.items()]
    tables.append(("[objects.NAME] of an object file (simulator; not part of a scene)",
                   ObjectTable))
    seen: set[type] = set()
    for _title, cls in tables:
        if cls in seen:
            continue
        seen.add(cls)
        names = [t for t, c in tables if c is cls]
        out += [f"## {' '.join(names)}", "", inspect.cleandoc(cls.__doc__ or ""), "",
                "| field | unit | default | meaning |", "| --- | --- | --- | --- |"]
        for name, unit, default, doc in field_docs(cls):
            out.append(f"| `{name}` | {unit} | `{default}` | {doc} |")
        out.append("")
    return "\n".join(out)
