"""The experiments of the paper's Section 5: the objects of Table 1, the estimates, the timeline.

An object's true size and its estimate (what the controller is told, along the squeeze axis
y_O; the other two sizes only set the inertia and the extent of the faces):

| object | k_e (N/m) | m_o (kg) | size x, y, z (m) | estimate of y (m) | f_d (N) | pushes |
| --- | --- | --- | --- | --- | --- | --- |
| balloon | 520 | 0.02 | sphere, 0.25 +- 0.003 (period 20 s) | 0.27 | 15 | 3 N, 45 s, 60 s |
| sponge | 1000 | 0.04 | 0.19, 0.12, 0.06 | 0.14 | 15 | 3 N, 45 s, 60 s |
| cardboard | 4500 | 0.3 | 0.10, 0.21, 0.15 | 0.22 | 40 | 20 N, 35 s, 53 s |
| plastic | 6100 | 0.5 | 0.20, 0.20, 0.20 | 0.22 | 40 | 20 N, 35 s, 53 s |

Pushes: peak along Z, down at the first time, up at the second.

The boxes use the paper's estimate of 0.22 m; the soft objects are 2 cm too wide, like the
plastic box. Each push lasts 2 s (sin^2 profile). Timeline: 0-10 s the arms go from their rest
posture (2 cm outside the estimated grasp points) to the object and squeeze it, the support
lets go once both tools squeeze (or at 10 s at the latest); from 10 s the object follows the
circle (Eq. 62) or our rectangle for one 80 s period: 90 s in all. The controller is told
f_d, the width estimate and the mass (Table 1's mass) through its ``params``.

**What the controller is told.** The scene's ``[object]`` estimate (``width_estimate``,
``mass_estimate``) and its ``[force] f_d`` stand, unless something overrides them: a preset of
Table 1 (above: its estimate, its true mass, its f_d), a user object that states its own
(``width_estimate``, ``mass_estimate``, ``f_d`` in its table), or the flags
``--width-estimate`` and ``--force``. Each override that changes a value is said in one line,
:attr:`Scenario.note`. The initial pose is always the scene's ``pose0``.

**User objects** are tables ``[objects.NAME]`` of a TOML file (``--object-file``; the fields
in docs/config.md), read by :func:`load_objects`. Their pushes default to the hard objects'.

Every field of an object file can be overridden by its name there (``friction=0.4``,
``stiffness=3000``, ``pushes=[[35, 2, -30]]``; :data:`OBJECT_FIELDS`), and every field of
:class:`Scenario` by a dotted name, for example ``plant.obj.mu=0.4``, ``plant.servo.tau=0.03``,
``trajectory.blend=2``,
``plant.pushes=[[35, 2, -30]]`` or ``plant.mismatch1.link_scale=1.01``
(:func:`apply_overrides`).

The effects of real hardware (docs/simulation.md, "Effects") are fields too:
``plant.delay.*`` (communication delay and jitter), ``plant.elastic.*`` (joint elasticity),
``plant.ft_filter.cutoff`` (the F/T sensors' own filter), ``plant.obj.stiffness_amplitude``
and ``plant.obj.face_amplitude`` (contact stiffness and width varying along the path). The
override ``preset=hardware`` (:data:`PRESETS`) turns them all on at once, before any other
override, so ``--set preset=hardware --set plant.delay.cycles=2`` changes one of them.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from modelgen.config import MAX_MAGNITUDE, ObjectSection, ObjectTable, load_object_file
from modelgen.errors import NnvsicError
from modelgen.sim.trajectories import Trajectory, UserPath, make_trajectory
from modelgen.sim.world import PUSH_KINDS, ObjectParams, PlantParams, Push, SupportParams

__all__ = [
    "HARD",
    "OBJECTS",
    "OBJECT_FIELDS",
    "PRESETS",
    "SOFT",
    "ObjectSpec",
    "Scenario",
    "ScenarioChoice",
    "apply_overrides",
    "load_objects",
    "make_scenario",
    "push_of_row",
    "resolve_object",
]


@dataclass(frozen=True)
class ObjectSpec:
    """One object of Table 1 with our choices for the experiment.

    Attributes
    ----------
    obj : ObjectParams
        The true object.
    width_estimate : float or None
        What the controller is told about the width along y_O (m); None: the scene's.
    f_d : float or None
        Desired internal force (N); None: the scene's ``[force] f_d``.
    pushes : tuple of Push
        Disturbances during the run.
    hard : bool
        Table 3 (hard) or Table 4 (soft).
    mass_estimate : float or None
        Mass told to the controller (kg); None: the scene's ``[object] mass_estimate``.
    label : str
        Name shown in tables and figures.
    paper_object : bool
        One of Table 1 (paper columns and names) or a user's object (neither).
    """

    obj: ObjectParams
    width_estimate: float | None
    f_d: float | None
    pushes: tuple[Push, ...]
    hard: bool
    mass_estimate: float | None = None
    label: str = ""
    paper_object: bool = True


MAX_SIZE = 2.0
"""Largest extent of an object and of the width told to the controller (m): the scene's
bound of ``[object] width_estimate``."""

HARD_PUSHES = (Push(35.0, 2.0, -20.0), Push(53.0, 2.0, 20.0))
"""Pushes on the boxes (Fig. 11/14: near 35 s and 53 s): 20 N peak, 2 s, down then up."""

SOFT_PUSHES = (Push(45.0, 2.0, -3.0), Push(60.0, 2.0, 3.0))
"""Pushes on the soft objects: 3 N peak, 2 s, after the slowest settling of Table 4 (39 s)."""

OBJECTS: dict[str, ObjectSpec] = {
    "balloon": ObjectSpec(
        obj=ObjectParams(name="balloon", stiffness=520.0, mass=0.02, size=(0.25, 0.25, 0.25),
                         shape="sphere", width_amplitude=0.003, width_period=20.0),
        width_estimate=0.27, f_d=15.0, pushes=SOFT_PUSHES, hard=False,
        mass_estimate=0.02, label="Balloon"),
    "sponge": ObjectSpec(
        obj=ObjectParams(name="sponge", stiffness=1000.0, mass=0.04, size=(0.19, 0.12, 0.06)),
        width_estimate=0.14, f_d=15.0, pushes=SOFT_PUSHES, hard=False,
        mass_estimate=0.04, label="Sponge"),
    "cardboard": ObjectSpec(
        obj=ObjectParams(name="cardboard", stiffness=4500.0, mass=0.3, size=(0.10, 0.21, 0.15)),
        width_estimate=0.22, f_d=40.0, pushes=HARD_PUSHES, hard=True,
        mass_estimate=0.3, label="Cardboard box"),
    "plastic": ObjectSpec(
        obj=ObjectParams(name="plastic", stiffness=6100.0, mass=0.5, size=(0.2, 0.2, 0.2)),
        width_estimate=0.22, f_d=40.0, pushes=HARD_PUSHES, hard=True,
        mass_estimate=0.5, label="Plastic box"),
}
"""The four objects of Table 1, in the order soft to hard."""

HARD = ("plastic", "cardboard")
"""Objects of Table 3, in its order."""

SOFT = ("sponge", "balloon")
"""Objects of Table 4, in its order."""

T_START = 10.0
"""Start of the trajectory (s): the paper's 0-10 s approach."""

PERIOD = 80.0
"""Period of both trajectories (s)."""

PRESETS: dict[str, dict[str, str]] = {
    "none": {},
    "hardware": {
        # commands 1-2 periods late (5-10 ms), readings 0-1 period late
        "plant.delay.cycles": "1",
        "plant.delay.jitter": "1",
        "plant.delay.sensor_cycles": "0",
        "plant.delay.sensor_jitter": "1",
        # harmonic-drive joints, K1 class of a mid-size component set; links from the URDF
        "plant.elastic.stiffness": "[1e4]",
        "plant.elastic.damping_ratio": "0.05",
        # the F/T sensor's internal low-pass (time constant 8 ms)
        "plant.ft_filter.cutoff": "20",
        # contact stiffness +-20 % and width +-1 mm along the path, 4 periods per lap
        "plant.obj.stiffness_amplitude": "0.2",
        "plant.obj.stiffness_period": "20",
        "plant.obj.face_amplitude": "0.001",
        "plant.obj.face_period": "20",
    },
}
"""Named sets of overrides (``preset=NAME``): ``hardware`` turns on every effect at the
typical value of docs/simulation.md ("Effects"); ``none`` is the ideal plant."""


@dataclass(frozen=True)
class Scenario:
    """One experiment: the plant, the desired trajectory and what the controller is told.

    Attributes
    ----------
    name : str
        The object's name.
    trajectory : PaperTrajectory or PathTrajectory
        The desired object trajectory (the paper's or a user's path).
    plant : PlantParams
        The true plant.
    f_d : float
        Desired internal force given to the controller (N).
    width_estimate : float
        Width along y_O given to the controller (m): r_1,2 = (0, -+w/2, 0).
    mass_estimate : float
        Object mass given to the controller (kg).
    duration : float
        Simulated time (s).
    seed : int
        Seed of the sensor noise.
    band : float
        Settling band of the metrics (fraction of f_d).
    steady_window : float
        Steady window of the metrics (s).
    hard : bool
        Table 3 (hard) or Table 4 (soft).
    label : str
        The object's name in tables and figures.
    paper_object : bool
        An object of Table 1 (True) or a user's object.
    note : str
        One line naming what replaced the scene's estimate or f_d ("" when nothing did).
    preset : str
        The preset of effects applied (:data:`PRESETS`; "" or ``none``: none).
    release_at : float
        When the loop commands RELEASE (s; the first control instant at or after it; inf:
        never). The runtime refuses it (``NNVSIC_E_PHASE``) in a phase that cannot release.
    draws : bool
        Draw each F/T bias and each arm's calibration from the seed before the run
        (:mod:`modelgen.sim.draws`); False once drawn, and by default.
    """

    name: str
    trajectory: Trajectory
    plant: PlantParams
    f_d: float
    width_estimate: float
    mass_estimate: float
    duration: float = T_START + PERIOD
    seed: int = 0
    band: float = 0.1
    steady_window: float = 20.0
    hard: bool = True
    label: str = ""
    paper_object: bool = True
    note: str = ""
    preset: str = ""
    release_at: float = math.inf
    draws: bool = False

    @property
    def first_push(self) -> float | None:
        """Onset of the first push inside the run (s), or None."""
        starts = [p.t0 for p in self.plant.pushes if p.t0 < self.duration and p.force != 0.0]
        return min(starts) if starts else None


def push_of_row(row: Any, where: str) -> Push:
    """A :class:`Push` from a row ``[t0, duration, force]`` or ``[t0, duration, force, kind]``.

    ``kind`` is one of :data:`modelgen.sim.world.PUSH_KINDS` (default ``z``).

    Raises
    ------
    NnvsicError
        For a row of another length, a value that is not a number, or an unknown kind.
    """
    items = list(row) if isinstance(row, list | tuple) else [row]
    kinds = ", ".join(PUSH_KINDS)
    if len(items) not in (3, 4):
        raise NnvsicError(f"{where}: a push is [t0, duration, force] or [t0, duration, force, "
                          f"kind] (kind: {kinds}), got {items!r}")
    kind = str(items[3]) if len(items) == 4 else "z"
    if kind not in PUSH_KINDS:
        raise NnvsicError(f"{where}: push kind must be one of {kinds}, got {kind!r}")
    try:
        t0, dur, force = (float(x) for x in items[:3])
    except (TypeError, ValueError) as exc:
        raise NnvsicError(f"{where}: t0, duration and force of a push are numbers, got "
                          f"{items[:3]!r}") from exc
    if not all(math.isfinite(x) for x in (t0, dur, force)) or dur < 0.0:
        raise NnvsicError(f"{where}: t0, duration and force of a push are finite and the "
                          f"duration >= 0 s, got {items[:3]!r}")
    return Push(t0, dur, force, kind)


def _coerce(current: Any, raw: str, where: str) -> Any:
    """Turn the text ``raw`` into a value of the type of ``current``."""
    try:
        value = json.loads(raw)
    except json.JSONDecodeError:
        value = raw
    try:
        if isinstance(current, bool):
            if isinstance(value, bool):
                return value
            if str(raw).lower() in ("true", "false", "1", "0"):
                return str(raw).lower() in ("true", "1")
            raise ValueError(raw)
        if isinstance(current, int):
            return int(value)
        if isinstance(current, float):
            return float(value)
        if isinstance(current, str):
            return str(raw)
        if isinstance(current, tuple):
            items = value if isinstance(value, list) else [value]
            if current and isinstance(current[0], Push) or where.endswith("pushes"):
                return tuple(push_of_row(item, where) for item in items)
            return tuple(float(x) for x in items)
    except (TypeError, ValueError) as exc:
        raise NnvsicError(f"override {where}: cannot read {raw!r} as "
                          f"{type(current).__name__}") from exc
    raise NnvsicError(f"override {where}: cannot set a {type(current).__name__}")


def _replace_path(obj: Any, path: list[str], raw: str, where: str) -> Any:
    if not dataclasses.is_dataclass(obj) or isinstance(obj, type):
        raise NnvsicError(f"override {where}: not a parameter")
    names = {f.name for f in dataclasses.fields(obj)}
    head = path[0]
    if head not in names:
        also = (f"; or an object file's field: {', '.join(OBJECT_FIELDS)}"
                if isinstance(obj, Scenario) else "")
        raise NnvsicError(f"override {where}: unknown field '{head}' (known: "
                          f"{', '.join(sorted(names))}{also})")
    current = getattr(obj, head)
    new = (_coerce(current, raw, where) if len(path) == 1
           else _replace_path(current, path[1:], raw, where))
    try:
        return dataclasses.replace(obj, **{head: new})
    except ValueError as exc:
        raise NnvsicError(f"override {where}: {exc}") from exc


OBJECT_FIELDS: dict[str, str] = {
    "size": "plant.obj.size", "stiffness": "plant.obj.stiffness", "mass": "plant.obj.mass",
    "label": "label", "shape": "plant.obj.shape",
    "damping_ratio": "plant.obj.normal_damping_ratio", "friction": "plant.obj.mu",
    "width_amplitude": "plant.obj.width_amplitude", "width_period": "plant.obj.width_period",
    "f_d": "f_d", "width_estimate": "width_estimate", "mass_estimate": "mass_estimate",
    "pushes": "plant.pushes",
}
"""Every field of an object file's ``[objects.NAME]`` table (:class:`ObjectTable`) by its
name there, with the scenario field it sets: ``--set friction=0.4`` is ``plant.obj.mu=0.4``."""


def apply_overrides(scenario: Scenario, overrides: Mapping[str, str]) -> Scenario:
    """Return the scenario with fields set by name (``{"friction": "0.4"}``).

    A name is an object file's field name (:data:`OBJECT_FIELDS`: ``friction``, ``stiffness``,
    ``pushes``...), meaning what it means in an ``[objects.NAME]`` table, or the dotted path of
    any field of :class:`Scenario` (``plant.obj.mu``, ``plant.servo.tau``). Values are read as
    JSON where they parse (numbers, lists, booleans), else as text, and converted to the
    field's type; pushes take a list of ``[t0, duration, force]`` or ``[t0, duration, force,
    kind]`` (:func:`push_of_row`). The key ``preset`` applies the named set of
    :data:`PRESETS` first, whatever its position.

    Raises
    ------
    NnvsicError
        For an unknown field or a value of the wrong type.
    """
    out = scenario
    if "preset" in overrides:
        name = str(overrides["preset"]).strip()
        if name not in PRESETS:
            raise NnvsicError(f"unknown preset '{name}' (known: {', '.join(PRESETS)})")
        for key, raw in PRESETS[name].items():
            out = _replace_path(out, key.split("."), raw, key)
        out = dataclasses.replace(out, preset=name)
    for key, raw in overrides.items():
        if key != "preset":
            out = _replace_path(out, OBJECT_FIELDS.get(key, key).split("."), raw, key)
    _check(out)
    return out


def _check(s: Scenario) -> None:
    ob = s.plant.obj
    checks = [
        (s.duration > 0.0, f"duration must be > 0 s, got {s.duration}"),
        (ob.stiffness > 0.0, f"stiffness must be > 0 N/m, got {ob.stiffness}"),
        (ob.stiffness <= MAX_MAGNITUDE, f"stiffness must be <= {MAX_MAGNITUDE:g} N/m, got "
                                        f"{ob.stiffness:g}"),
        (ob.mass > 0.0, f"object mass must be > 0 kg, got {ob.mass}"),
        (ob.mass <= MAX_MAGNITUDE, f"object mass must be <= {MAX_MAGNITUDE:g} kg, got "
                                   f"{ob.mass:g}"),
        (min(ob.size) > 0.0, f"object size must be > 0 m, got {ob.size}"),
        (all(math.isfinite(x) and x <= MAX_SIZE for x in ob.size),
         f"object size must be <= {MAX_SIZE:g} m, got {ob.size}"),
        (s.width_estimate <= MAX_SIZE, f"width estimate must be <= {MAX_SIZE:g} m, got "
                                       f"{s.width_estimate:g}"),
        (math.isfinite(s.f_d) and s.f_d <= MAX_MAGNITUDE,
         f"desired force must be <= {MAX_MAGNITUDE:g} N, got {s.f_d:g}"),
        (s.seed >= 0, f"seed must be >= 0, got {s.seed}"),
        (ob.width_amplitude < 0.5 * ob.size[1], "width amplitude must be < half the width"),
        (s.width_estimate > 0.0, f"width estimate must be > 0 m, got {s.width_estimate}"),
        (s.f_d >= 0.0, f"desired force must be >= 0 N, got {s.f_d}"),
        (ob.mu >= 0.0, f"friction coefficient must be >= 0, got {ob.mu}"),
        (s.plant.servo.tau >= 0.0, f"servo time constant must be >= 0 s, got "
                                   f"{s.plant.servo.tau}"),
        (s.plant.servo.delay_cycles >= 0, "servo delay must be >= 0 cycles"),
        *((all(math.isfinite(v) and v >= 0.0 for v in scale),
           f"plant.servo.tau_scale{i + 1}: every factor must be finite and >= 0, got "
           f"{list(scale)}")
          for i, scale in enumerate((s.plant.servo.tau_scale1, s.plant.servo.tau_scale2))),
        (ob.shape in ("box", "sphere"), f"object shape must be box or sphere, got {ob.shape}"),
        (math.isfinite(s.duration) and s.duration <= 3600.0, "duration must be <= 3600 s"),
        (s.release_at >= 0.0, f"release time must be >= 0 s (inf: none), got {s.release_at}"),
        (len(s.plant.twist0) == 6 and all(math.isfinite(x) for x in s.plant.twist0),
         f"plant.twist0 takes 6 finite values [v; omega], got {list(s.plant.twist0)}"),
        *_effect_checks(s),
    ]
    for ok, msg in checks:
        if not ok:
            raise NnvsicError(msg)


def load_objects(path: str | Path) -> dict[str, ObjectSpec]:
    """The user objects of an object file (``[objects.NAME]`` tables), by NAME.

    Raises
    ------
    NnvsicError
        For a bad file, or a NAME that is a preset of Table 1 (a user's object never takes
        a paper object's name, so no table shows it with the paper's values).
    """
    tables = load_object_file(path)
    out: dict[str, ObjectSpec] = {}
    for name, t in tables.items():
        if name in OBJECTS:
            raise NnvsicError(f"{Path(path).name} [objects.{name}]: '{name}' is a preset of "
                              f"Table 1 ({', '.join(OBJECTS)}); give your object another name")
        out[name] = _spec_of(name, t)
    return out


def _spec_of(name: str, t: ObjectTable) -> ObjectSpec:
    size = tuple(float(x) for x in t.size)
    if t.width_amplitude >= 0.5 * size[1]:
        raise NnvsicError(f"[objects.{name}] width_amplitude: must be < half the width "
                          f"size[1] = {size[1]:g} m")
    obj = ObjectParams(name=name, stiffness=t.stiffness, mass=t.mass,
                       size=(size[0], size[1], size[2]), shape=t.shape,
                       width_amplitude=t.width_amplitude, width_period=t.width_period,
                       normal_damping_ratio=t.damping_ratio, mu=t.friction)
    pushes = tuple(push_of_row(r, f"[objects.{name}] pushes") for r in t.pushes)
    return ObjectSpec(obj=obj, width_estimate=t.width_estimate, f_d=t.f_d, pushes=pushes,
                      hard=True, mass_estimate=t.mass_estimate, label=t.label or name,
                      paper_object=False)


def resolve_object(name: str, objects: Mapping[str, ObjectSpec] | None = None) -> ObjectSpec:
    """The object called ``name``: a user object of ``objects``, else a preset of Table 1.

    Raises
    ------
    NnvsicError
        For an unknown name (the message lists the known ones).
    """
    if objects and name in objects:
        return objects[name]
    if name in OBJECTS:
        return OBJECTS[name]
    known = list(objects or {}) + list(OBJECTS)
    raise NnvsicError(f"unknown object '{name}' (known: {', '.join(known)})")


def _told(name: str, spec: ObjectSpec, flag: float | None, flag_name: str,
          own: float | None, scene: float, unit: str, field_name: str) -> tuple[float, str]:
    """The value told to the controller and, when it is not the scene's, a note part."""
    if flag is not None:
        value, source = float(flag), flag_name
    elif own is not None:
        value = float(own)
        source = f"preset '{name}'" if spec.paper_object else f"object '{name}'"
    else:
        return float(scene), ""
    if math.isclose(value, scene, rel_tol=0.0, abs_tol=1e-12):
        return value, ""
    return value, f"{field_name} {value:g} {unit} (scene: {scene:g} {unit}) from {source}"


def _effect_checks(s: Scenario) -> list[tuple[bool, str]]:
    """The ranges of the effects' fields (docs/simulation.md, "Effects")."""
    pp = s.plant
    dl, el, ob = pp.delay, pp.elastic, pp.obj
    limit = 3600

    def finite_pos(values: tuple[float, ...]) -> bool:
        return all(math.isfinite(x) and x > 0.0 for x in values)

    return [
        (all(0 <= x <= limit for x in (dl.cycles, dl.jitter, dl.sensor_cycles,
                                         dl.sensor_jitter)),
         f"plant.delay: cycles and jitters must be whole control periods from 0 to {limit}"),
        (finite_pos(el.stiffness), f"plant.elastic.stiffness must be > 0, got "
                                   f"{list(el.stiffness)}"),
        (finite_pos(el.inertia), f"plant.elastic.inertia must be > 0, got "
                                 f"{list(el.inertia)}"),
        (math.isfinite(el.damping_ratio) and el.damping_ratio >= 0.0,
         f"plant.elastic.damping_ratio must be >= 0, got {el.damping_ratio}"),
        (math.isfinite(pp.ft_filter.cutoff) and pp.ft_filter.cutoff >= 0.0,
         f"plant.ft_filter.cutoff must be >= 0 Hz (0: off), got {pp.ft_filter.cutoff}"),
        (0.0 <= ob.stiffness_amplitude < 1.0,
         f"plant.obj.stiffness_amplitude must be in [0, 1), got {ob.stiffness_amplitude}"),
        (ob.face_amplitude >= 0.0 and ob.width_amplitude >= 0.0
         and ob.width_amplitude + ob.face_amplitude < 0.5 * ob.size[1],
         "plant.obj: width and face amplitudes must be >= 0 and together < half the width"),
        (all(math.isfinite(x) and x > 0.0 for x in (ob.stiffness_period, ob.face_period,
                                                     ob.width_period)),
         "plant.obj: the periods of the variations must be > 0 s"),
    ]


@dataclass(frozen=True)
class ScenarioChoice:
    """What a user chooses of one scenario: the one list of these choices.

    :func:`make_scenario` takes them (one by one as keywords, or whole),
    :func:`modelgen.experiments.case.run_case` passes them through, and ``nnvsic simulate``
    fills them from its flags (:meth:`from_flags`, by field name).

    Attributes
    ----------
    name : str
        A user object of ``objects``, or ``balloon``, ``sponge``, ``cardboard``, ``plastic``.
    trajectory : str or UserPath
        ``circle``, ``rectangle``, a loaded path (:class:`UserPath`) or a path file's name
        (:func:`modelgen.sim.trajectories.load_path`, without the speed check).
    duration : float or None
        Simulated time (s); default 90 (10 s approach + one 80 s period), for a path
        10 s + its last sample's t.
    seed : int
        Seed of the sensor noise.
    stiffness, width, width_estimate, force : float or None
        Overrides of k_e (N/m), the true width (m; a sphere's diameter), the estimate given
        to the controller (m) and f_d (N).
    overrides : Mapping or None
        Any other field by dotted name (:func:`apply_overrides`).
    objects : Mapping or None
        User objects by name (:func:`load_objects`).
    release_at : float or None
        When the loop commands RELEASE (s; None: never; :attr:`Scenario.release_at`).
    draws : bool
        Draw the F/T biases and the arms' calibration from the seed (:attr:`Scenario.draws`).
    """

    name: str
    trajectory: str | UserPath = "circle"
    duration: float | None = None
    seed: int = 0
    stiffness: float | None = None
    width: float | None = None
    width_estimate: float | None = None
    force: float | None = None
    overrides: Mapping[str, str] | None = None
    objects: Mapping[str, ObjectSpec] | None = None
    release_at: float | None = None
    draws: bool = False

    @classmethod
    def from_flags(cls, args: Any, **given: Any) -> ScenarioChoice:
        """The choices of a command line (``args``: an :class:`argparse.Namespace`).

        Each field is taken from ``given``, else from ``args.<field>``, else its default.
        """
        values = {}
        for f in dataclasses.fields(cls):
            if f.name in given:
                values[f.name] = given[f.name]
            elif hasattr(args, f.name):
                values[f.name] = getattr(args, f.name)
        return cls(**values)

    def keywords(self) -> dict[str, Any]:
        """Every choice but ``name`` and ``trajectory``, as keywords of :func:`make_scenario`."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.name not in ("name", "trajectory")}


def make_scenario(
    name: str | ScenarioChoice,
    trajectory: str | UserPath = "circle",
    *,
    pose0: tuple[float, ...] = (0.0, 0.0, 0.885, 0.0, 0.0, 0.0),
    scene: ObjectSection | None = None,
    scene_f_d: float | None = None,
    **choices: Any,
) -> Scenario:
    """The scenario of one object and trajectory, with the command line's overrides.

    Parameters
    ----------
    name, trajectory, **choices
        The :class:`ScenarioChoice` (``name`` may be one whole; then nothing else of it is
        given): the object, the path, and by keyword any other of its fields (``duration``,
        ``seed``, ``stiffness``, ...).
    pose0
        Initial object pose (the controller config's ``object.pose0``), the start of the path.
    scene, scene_f_d
        The scene's ``[object]`` estimate and ``[force] f_d``, which stand unless the object
        or a flag overrides them (default: the schema's defaults).

    Raises
    ------
    NnvsicError
        Unknown object or trajectory, or a value out of range.
    TypeError
        A keyword that is no field of :class:`ScenarioChoice`.
    """
    if isinstance(name, ScenarioChoice):
        if choices:
            raise TypeError("make_scenario: a whole ScenarioChoice and keywords of it")
        choice = name
    else:
        choice = ScenarioChoice(name, trajectory, **choices)
    return _scenario(choice, pose0, scene, scene_f_d)


def _scenario(choice: ScenarioChoice, pose0: tuple[float, ...], scene: ObjectSection | None,
              scene_f_d: float | None) -> Scenario:
    name, trajectory, objects = choice.name, choice.trajectory, choice.objects
    stiffness, width, force = choice.stiffness, choice.width, choice.force
    spec = resolve_object(name, objects)
    traj = make_trajectory(trajectory, pose0, T_START, PERIOD)
    sc = scene if scene is not None else ObjectSection()
    s_f_d = 40.0 if scene_f_d is None else float(scene_f_d)
    obj = spec.obj
    if stiffness is not None:
        obj = dataclasses.replace(obj, stiffness=float(stiffness))
    if width is not None:
        w = float(width)
        size = (w, w, w) if obj.shape == "sphere" else (obj.size[0], w, obj.size[2])
        obj = dataclasses.replace(obj, size=size)
    w_est, n1 = _told(name, spec, choice.width_estimate, "--width-estimate", spec.width_estimate,
                      sc.width_estimate, "m", "width_estimate")
    m_est, n2 = _told(name, spec, None, "", spec.mass_estimate, sc.mass_estimate, "kg",
                      "mass_estimate")
    f_d, n3 = _told(name, spec, force, "--force", spec.f_d, s_f_d, "N", "f_d")
    parts = [x for x in (n1, n2, n3) if x]
    note = ("the simulator tells the controller other values than the scene's: "
            + "; ".join(parts)) if parts else ""
    plant = PlantParams(obj=obj, pushes=spec.pushes, pose0=tuple(pose0),  # type: ignore[arg-type]
                        support=SupportParams(release_force=0.5 * f_d, t_release=T_START))
    scen = Scenario(
        name=name,
        trajectory=traj,
        plant=plant,
        f_d=f_d,
        width_estimate=w_est,
        mass_estimate=m_est,
        duration=T_START + traj.period if choice.duration is None else float(choice.duration),
        seed=int(choice.seed),
        hard=spec.hard,
        label=spec.label or name,
        paper_object=spec.paper_object,
        note=note,
        release_at=math.inf if choice.release_at is None else float(choice.release_at),
        draws=bool(choice.draws),
    )
    return apply_overrides(scen, choice.overrides or {})


def release_period(scenario: Scenario, dt: float) -> int | None:
    """The control period k whose instant k dt is the first at or after ``release_at``.

    None when there is no release inside the run (``release_at`` inf or past the end).
    """
    if not math.isfinite(scenario.release_at) or scenario.release_at >= scenario.duration:
        return None
    return max(0, math.ceil(scenario.release_at / dt - 1e-9))
