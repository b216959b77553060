"""The simulator's object: the scene's estimate stands, user objects from TOML, their campaign."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from modelgen.cli import main
from modelgen.config import DEFAULT_CONFIG, load_config
from modelgen.errors import NnvsicError
from modelgen.experiments.campaign import Case, run_campaign
from modelgen.experiments.case import run_case
from modelgen.sim.loop import make_controller
from modelgen.sim.scenarios import OBJECTS, load_objects, make_scenario

OBJECT_FILE = """# two boxes of my lab
[objects.box30]
label = "30 cm foam box"
size = [0.3, 0.29, 0.3]
stiffness = 3000.0
mass = 0.4
friction = 0.8
damping_ratio = 0.2

[objects.ball]
shape = "sphere"
size = [0.2, 0.2, 0.2]
stiffness = 800.0
mass = 0.05
f_d = 12.0
width_estimate = 0.21
pushes = []
"""


@pytest.fixture()
def scene_30(tmp_path: Path) -> Path:
    """The default scene told of a 0.3 m, 0.35 kg object, f_d = 30 N."""
    text = DEFAULT_CONFIG.read_text().replace("width_estimate = 0.22", "width_estimate = 0.3")
    text = text.replace("mass_estimate = 0.3", "mass_estimate = 0.35").replace(
        "f_d = 40.0", "f_d = 30.0")
    path = tmp_path / "scene30.toml"
    path.write_text(text)
    return path


@pytest.fixture()
def object_file(tmp_path: Path) -> Path:
    path = tmp_path / "objects.toml"
    path.write_text(OBJECT_FILE)
    return path


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, list[str]]:
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = int(exc.code or 0)
    cap = capsys.readouterr()
    return rc, cap.out, [ln for ln in cap.err.splitlines() if ln.strip()]


def test_user_objects_are_read(object_file: Path) -> None:
    objs = load_objects(object_file)
    box, ball = objs["box30"], objs["ball"]
    assert (box.label, box.paper_object, box.obj.size, box.obj.mu) == ("30 cm foam box", False,
                                                                 (0.3, 0.29, 0.3), 0.8)
    assert box.obj.normal_damping_ratio == 0.2 and box.width_estimate is None
    assert len(box.pushes) == 2 and box.pushes[0].force == -20.0  # the hard objects' default
    assert ball.obj.shape == "sphere" and ball.pushes == () and ball.f_d == 12.0
    assert ball.label == "ball"


def test_push_rows_name_their_kind(tmp_path: Path) -> None:
    """A push row's optional fourth entry is its kind; --set pushes reads the same rows."""
    from modelgen import config
    from modelgen.sim import world
    from modelgen.sim.scenarios import apply_overrides
    from modelgen.sim.world import Push

    assert config.PUSH_KINDS == world.PUSH_KINDS
    rows = '[[35.0, 2.0, -20.0], [40.0, 1.0, 15.0, "squeeze"], [45.0, 1.0, 0.5, "twist"]]'
    want = (Push(35.0, 2.0, -20.0), Push(40.0, 1.0, 15.0, "squeeze"),
            Push(45.0, 1.0, 0.5, "twist"))
    path = _object_file(tmp_path / "kinds.toml", pushes=rows)
    by_file = make_scenario("lab", objects=load_objects(path), duration=30.0)
    assert by_file.plant.pushes == want
    base = make_scenario("lab", objects=load_objects(_object_file(tmp_path / "b.toml")),
                         duration=30.0)
    assert apply_overrides(base, {"pushes": rows}).plant.pushes == want
    assert apply_overrides(base, {"plant.pushes": '[[1, 2, 3, "z"]]'}).plant.pushes == (
        Push(1.0, 2.0, 3.0),)
    for bad, msg in (('[[1, 2, 3, "roll"]]', "push kind must be one of z, squeeze, twist"),
                     ("[[1, 2]]", "a push is [t0, duration, force] or"),
                     ('[[1, 2, "x", "z"]]', "t0, duration and force of a push are numbers"),
                     ("[[1, -2, 3]]", "the duration >= 0 s")):
        with pytest.raises(NnvsicError, match=re.escape(msg)):
            apply_overrides(base, {"pushes": bad})


def test_the_scene_estimate_stands_for_a_user_object(scene_30: Path, object_file: Path) -> None:
    """Width, mass and f_d told to the controller are the scene's; nothing to note."""
    objs = load_objects(object_file)
    ctrl = make_controller("python", "nnvsic", scene_30)
    res = run_case("box30", "circle", "nnvsic", backend="python", duration=0.02,
                   controller=ctrl, objects=objs)
    s = res.scenario
    assert (s.width_estimate, s.mass_estimate, s.f_d, s.note) == (0.3, 0.35, 30.0, "")
    assert s.label == "30 cm foam box" and not s.paper_object
    assert s.plant.obj.stiffness == 3000.0
    vals = ctrl.layout.params.unpack(ctrl.params)
    assert np.allclose(vals["object_r2"], [0.0, 0.15, 0.0])
    assert float(vals["object_mass_estimate"][0]) == 0.35
    # An object that states its own estimate and f_d overrides the scene's, and says so.
    s2 = make_scenario("ball", objects=objs, scene=ctrl.cfg.object, scene_f_d=30.0)
    assert (s2.width_estimate, s2.mass_estimate, s2.f_d) == (0.21, 0.35, 12.0)
    assert "width_estimate 0.21 m (scene: 0.3 m) from object 'ball'" in s2.note
    assert "f_d 12 N (scene: 30 N) from object 'ball'" in s2.note


def test_a_preset_or_a_flag_overriding_the_scene_says_so(
        scene_30: Path, object_file: Path, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    base = ["simulate", "--config", str(scene_30), "--trajectory", "circle", "--method", "cic",
            "--backend", "python", "--duration", "0.02", "--no-plots"]
    rc, _, err = _run([*base, "--object", "plastic", "--out", str(tmp_path / "a")], capsys)
    assert rc == 0
    notes = [ln for ln in err if ln.startswith("nnvsic: note:")]
    assert len(notes) == 1
    for part in ("width_estimate 0.22 m (scene: 0.3 m) from preset 'plastic'",
                 "mass_estimate 0.5 kg (scene: 0.35 kg) from preset 'plastic'",
                 "f_d 40 N (scene: 30 N) from preset 'plastic'"):
        assert part in notes[0]
    rc, out, err = _run([*base, "--object-file", str(object_file), "--object", "box30",
                         "--out", str(tmp_path / "b")], capsys)
    assert rc == 0 and not any("note" in ln for ln in err)
    assert out.startswith("30 cm foam box / circle / cic")
    m = json.loads((tmp_path / "b" / "metrics.json").read_text())
    assert m["scenario"]["width_estimate"] == 0.3 and m["scenario"]["label"] == "30 cm foam box"
    rc, _, err = _run([*base, "--object-file", str(object_file), "--object", "box30",
                       "--width-estimate", "0.28", "--out", str(tmp_path / "c")], capsys)
    assert rc == 0
    assert [ln for ln in err if "note" in ln] == [
        "nnvsic: note: the simulator tells the controller other values than the scene's: "
        "width_estimate 0.28 m (scene: 0.3 m) from --width-estimate"]


BAD_OBJECTS = {
    "unknown key": ('[objects.a]\nsize = [0.1, 0.1, 0.1]\nstiffness = 1.0\nmass = 1.0\n'
                    'colour = "red"\n', "objects.toml [objects.a]: unknown key 'colour'"),
    "missing field": ('[objects.a]\nsize = [0.1, 0.1, 0.1]\nmass = 1.0\n',
                      "[objects.a] stiffness: missing (required)"),
    "negative": ('[objects.a]\nsize = [0.1, 0.1, 0.1]\nstiffness = -5.0\nmass = 1.0\n',
                 "[objects.a] stiffness: must be >= 1e-06, got -5.0"),
    "shape": ('[objects.a]\nsize = [0.1, 0.1, 0.1]\nstiffness = 5.0\nmass = 1.0\n'
              'shape = "cone"\n', "[objects.a] shape: must be one of box, sphere"),
    "pushes": ('[objects.a]\nsize = [0.1, 0.1, 0.1]\nstiffness = 5.0\nmass = 1.0\n'
               'pushes = [[35.0, 2.0]]\n', "[objects.a] pushes[0]: expected 3 numbers"),
    "push kind": ('[objects.a]\nsize = [0.1, 0.1, 0.1]\nstiffness = 5.0\nmass = 1.0\n'
                  'pushes = [[35.0, 2.0, 5.0, "roll"]]\n',
                  "[objects.a] pushes[0][3]: the kind must be one of z, squeeze, twist"),
    "push kind alone": ('[objects.a]\nsize = [0.1, 0.1, 0.1]\nstiffness = 5.0\nmass = 1.0\n'
                        'pushes = [[35.0, 2.0, "z"]]\n',
                        "[objects.a] pushes[0]: expected 3 numbers [t0, duration, force], "
                        "optionally then a kind (z, squeeze, twist)"),
    "preset name": ('[objects.plastic]\nsize = [0.1, 0.1, 0.1]\nstiffness = 5.0\nmass = 1.0\n',
                    "'plastic' is a preset of Table 1"),
    "not objects": ('[object]\nsize = 1\n', "unknown table [object]"),
    "malformed": ('[objects.a\n', "malformed TOML"),
}


@pytest.mark.parametrize("case", sorted(BAD_OBJECTS))
def test_bad_object_file_is_one_line(case: str, tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    text, msg = BAD_OBJECTS[case]
    path = tmp_path / "objects.toml"
    path.write_text(text)
    with pytest.raises(NnvsicError, match=re.escape(msg)):
        load_objects(path)
    rc, _, err = _run(["simulate", "--object-file", str(path), "--trajectory", "circle",
                       "--method", "cic", "--backend", "python", "--out",
                       str(tmp_path / "x")], capsys)
    assert rc == 2 and len(err) == 1 and err[0].startswith("nnvsic: error:") and msg in err[0]
    assert not (tmp_path / "x").exists()


def test_object_choice(object_file: Path, tmp_path: Path,
                       capsys: pytest.CaptureFixture[str]) -> None:
    """--object names a preset or a file's object; it may be left out for a one-object file."""
    base = ["simulate", "--trajectory", "circle", "--method", "cic", "--backend", "python",
            "--duration", "0.01", "--no-plots", "--out", str(tmp_path / "x")]
    rc, _, err = _run([*base, "--object-file", str(object_file)], capsys)
    assert rc == 2 and "holds 2 objects (box30, ball); name one" in err[-1]
    rc, _, err = _run(base, capsys)
    assert rc == 2 and "--object is required" in err[-1]
    rc, _, err = _run([*base, "--object-file", str(object_file), "--object", "rock"], capsys)
    assert rc == 2 and "unknown object 'rock' (known: box30, ball, balloon" in err[-1]
    one = tmp_path / "one.toml"
    one.write_text(OBJECT_FILE.split("[objects.ball]")[0])
    rc, out, _ = _run([*base, "--object-file", str(one)], capsys)
    assert rc == 0 and out.startswith("30 cm foam box")


def test_campaign_over_user_objects_has_no_paper_columns(object_file: Path, scene_30: Path,
                                                         tmp_path: Path) -> None:
    objs = load_objects(object_file)
    cases = [Case("box30", "circle", "cic"), Case("box30", "circle", "nnvsic"),
             Case("box30", "circle", "nnvsic-paper")]
    run_campaign(tmp_path, backend="python", config=str(scene_30), duration=1.0, cases=cases,
                 progress=False, objects=objs)
    table = (tmp_path / "table.md").read_text()
    assert "## Your objects (no paper values)" in table
    assert "| 30 cm foam box (f_d = 30 N) | Circle | NNVSIC |" in table
    for paper in ("(paper)", "Table 3", "Table 4", "Plastic box", "Cardboard", "Sponge",
                  "Balloon"):
        assert paper not in table, paper
    assert "(" not in table.split("## Your objects")[1].split("## Printed laws")[0].replace(
        "(no paper values)", "").replace("(f_d = 30 N)", "").replace("(CIC)", "").replace(
        "(N)", "").replace("(s)", "").replace("(%)", "").replace("(N s)", "")
    doc = json.loads((tmp_path / "results.json").read_text())
    assert all(c["paper"] is None and c["object_label"] == "30 cm foam box"
               for c in doc["cases"])
    assert (tmp_path / "radar_objects.png").exists()
    assert not (tmp_path / "radar_hard.png").exists()
    assert (tmp_path / "force_box30_circle.png").exists()
    assert set(OBJECTS) == {"balloon", "sponge", "cardboard", "plastic"}


def test_campaign_of_presets_keeps_the_paper_columns(tmp_path: Path) -> None:
    cases = [Case("plastic", "circle", "cic")]
    run_campaign(tmp_path, backend="python", duration=0.5, cases=cases, progress=False)
    table = (tmp_path / "table.md").read_text()
    assert "| Plastic box | Circle | Method 1 (CIC) |" in table and "(9.96)" in table
    assert "Your objects" not in table and "Table 4" not in table
    assert load_config().object.width_estimate == 0.22


def test_a_user_object_never_takes_a_paper_row(object_file: Path, tmp_path: Path) -> None:
    """A user object gets no paper value and no paper name, even named like a preset.

    (The file loader refuses such a name; through the API it can still be given.)
    """
    own = load_objects(object_file)["box30"]
    cases = [Case("plastic", "circle", "cic")]
    run_campaign(tmp_path, backend="python", duration=0.5, cases=cases, progress=False,
                 objects={"plastic": own})
    table = (tmp_path / "table.md").read_text()
    assert "Plastic box" not in table and "(9.96)" not in table and "Table 3" not in table
    assert "| 30 cm foam box (f_d = 40 N) | Circle | Method 1 (CIC) |" in table
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["cases"][0]["paper"] is None


BASE_OBJECT = {"size": "[0.3, 0.25, 0.2]", "stiffness": "3000.0", "mass": "0.4"}


def _object_file(path: Path, **fields: str) -> Path:
    """An object file of one object ``lab``: BASE_OBJECT with ``fields`` (TOML text) over it."""
    table = {**BASE_OBJECT, **fields}
    path.write_text("[objects.lab]\n" + "".join(f"{k} = {v}\n" for k, v in table.items()))
    return path

# an object file's field: (its value in the TOML, the same value as --set text)
OBJECT_VALUES = {
    "size": ("[0.3, 0.26, 0.2]", "[0.3, 0.26, 0.2]"), "stiffness": ("3100.0", "3100"),
    "mass": ("0.45", "0.45"), "label": ('"my box"', "my box"),
    "shape": ('"sphere"', "sphere"), "damping_ratio": ("0.3", "0.3"),
    "friction": ("0.35", "0.35"), "width_amplitude": ("0.004", "0.004"),
    "width_period": ("7.0", "7"), "f_d": ("22.0", "22"), "width_estimate": ("0.27", "0.27"),
    "mass_estimate": ("0.41", "0.41"), "pushes": ("[[20.0, 1.0, -5.0]]", "[[20, 1, -5]]"),
}


def test_set_takes_the_object_files_names(tmp_path: Path) -> None:
    """``--set friction=0.35`` means what ``friction = 0.35`` in the object file means."""
    import dataclasses
    import typing

    from modelgen.config import ObjectTable
    from modelgen.sim.scenarios import OBJECT_FIELDS, apply_overrides

    assert set(OBJECT_FIELDS) == set(typing.get_type_hints(ObjectTable))
    assert set(OBJECT_VALUES) == set(OBJECT_FIELDS)
    base_path = _object_file(tmp_path / "base.toml")
    base = make_scenario("lab", objects=load_objects(base_path), duration=30.0)
    for name, (toml, text) in OBJECT_VALUES.items():
        path = _object_file(tmp_path / f"{name}.toml", **{name: toml})
        by_file = make_scenario("lab", objects=load_objects(path), duration=30.0)
        by_set = apply_overrides(base, {name: text})
        assert by_set != base, name
        if name == "f_d":  # the object's f_d also sets the support's release force at the
            # start (0.5 f_d, as --force does); --set f_d, the scenario's field, leaves it
            assert by_file.plant.support.release_force == 0.5 * by_file.f_d
            by_file = dataclasses.replace(by_file, plant=by_set.plant)
        assert dataclasses.replace(by_set, note="") == dataclasses.replace(by_file, note=""), name
        path_set = apply_overrides(base, {OBJECT_FIELDS[name]: text})  # the dataclass path too
        assert path_set == by_set, name
    with pytest.raises(NnvsicError, match="unknown field 'frction'.*object file's field: size, "
                                          "stiffness, mass"):
        apply_overrides(base, {"frction": "0.3"})


def test_every_scenario_choice_is_a_simulate_flag() -> None:
    """ScenarioChoice is the one list: `nnvsic simulate` fills each field from its flag."""
    import dataclasses

    from modelgen.cli.main import build_parser
    from modelgen.sim.scenarios import ScenarioChoice

    args = build_parser().parse_args(
        ["simulate", "--method", "nnvsic", "--out", "x", "--duration", "2", "--seed", "7",
         "--stiffness", "900",
         "--width", "0.3", "--width-estimate", "0.31", "--force", "12",
         "--trajectory", "rectangle"])
    given = {"name": "sponge", "overrides": {"plant.obj.mu": "0.4"}, "objects": None}
    choice = ScenarioChoice.from_flags(args, **given)
    for f in dataclasses.fields(ScenarioChoice):
        assert f.name in given or hasattr(args, f.name), f"no simulate flag for {f.name}"
    assert choice == ScenarioChoice("sponge", "rectangle", duration=2.0, seed=7,
                                    stiffness=900.0, width=0.3, width_estimate=0.31,
                                    force=12.0, overrides={"plant.obj.mu": "0.4"})
    whole = make_scenario(choice)
    assert whole == make_scenario("sponge", "rectangle", **choice.keywords())
    assert (whole.duration, whole.seed, whole.f_d, whole.width_estimate) == (2.0, 7, 12.0, 0.31)
    assert whole.plant.obj.mu == 0.4
    with pytest.raises(TypeError, match="a whole ScenarioChoice and keywords"):
        make_scenario(choice, seed=1)
