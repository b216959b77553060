"""Hostile scenes: injected names and values that the generator cannot turn into C.

Issue 9, items 1 and 4. Each bad scene must be refused by ``nnvsic generate`` with exit
status 2, exactly one line on stderr (file descriptor 2, so urdfdom's own prints count) and
nothing written. Behind the
config's checks, :func:`modelgen.export.generate.check_emitted` scans every rendered tree; it
is tested here by handing it configs that bypass the loader.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

from modelgen.cli import main
from modelgen.config import DATA_DIR, DEFAULT_CONFIG, MAX_MAGNITUDE, SceneConfig, load_config
from modelgen.errors import NnvsicError
from modelgen.export.generate import c_text_problem, check_emitted, mk_text_problem, render_tree
from modelgen.robots import ArmModel, build_scene

Scene = tuple[SceneConfig, tuple[ArmModel, ArmModel]]

ARM9 = DATA_DIR / "urdf" / "nnvsic_arm9.urdf"
DEFAULT_TEXT = DEFAULT_CONFIG.read_text()
Q_REST = "q_rest = [0.0, 0.0, 0.0, 1.1491, 0.0, 1.3468, 0.0, -0.9251, 0.0]"


def scene(tmp_path: Path, *edits: tuple[str, str], urdf: Path | None = None,
          extra: str = "", name: str = "scene.toml") -> Path:
    """The default scene with text edits (each ``old`` must occur), written to ``tmp_path``."""
    text = DEFAULT_TEXT
    if urdf is not None:
        text = text.replace('urdf = "package:nnvsic_arm9.urdf"', f'urdf = "{urdf}"')
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new, 1)
    path = tmp_path / name
    path.write_text(text + extra)
    return path


def urdf_with(tmp_path: Path, old: str, new: str, name: str = "arm.urdf") -> Path:
    """A copy of nnvsic_arm9.urdf with one text edit."""
    text = ARM9.read_text()
    assert old in text, old
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return path


def refused(tmp_path: Path, config: Path, capfd: pytest.CaptureFixture[str]) -> str:
    """Run ``nnvsic generate`` on ``config``: exit 2, one line on fd 2, nothing written."""
    out = tmp_path / "gen"
    rc = main(["generate", "--config", str(config), "--out", str(out)])
    err = capfd.readouterr().err
    assert rc == 2, err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("nnvsic: error: ")
    assert not out.exists()
    return lines[0]


# --- item 1: every text that reaches C, Make or a comment ----------------------------------

INJECTIONS = {
    "makefile": ("x\\n$(shell touch MARKER)\\n", r"'x\\n\$\(shell touch MARKER\)\\n'"),
    "comment": ("x */ int evil; /*", r"'x \*/ int evil; /\*'"),
    "quote": ('x\\" \\"y', r"""'x" "y'"""),
    "backslash": ("x\\\\", r"'x\\\\'"),
    "non-ascii": ("szene-\u00fc", r"'szene-\\xfc'"),
    "empty": ("", "''"),
    "too long": ("a" * 65, "'a{65}'"),
}


@pytest.mark.parametrize("kind", INJECTIONS)
def test_scene_name_injection_is_refused(kind: str, tmp_path: Path,
                                         capfd: pytest.CaptureFixture[str],
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    value, shown = INJECTIONS[kind]
    path = scene(tmp_path, ('name = "default"', f'name = "{value}"'))
    line = refused(tmp_path, path, capfd)
    assert re.search(r"scene\.toml \[scene\] name: " + shown + " is refused", line), line
    assert not (tmp_path / "MARKER").exists()


def test_safe_scene_names_are_accepted(tmp_path: Path) -> None:
    for name in ("Two arms 1.2m", "ur5_v2+gripper", "9"):
        path = scene(tmp_path, ('name = "default"', f'name = "{name}"'))
        assert load_config(path).scene.name == name


@pytest.mark.parametrize("joint", ["joint1 */ int evil; /*", "joint1&#10;$(shell x)",
                                   "joint1&quot;", "joint1\\", "joint\u00fc", "joint 1"])
def test_urdf_joint_name_injection_is_refused(joint: str, tmp_path: Path,
                                              capfd: pytest.CaptureFixture[str]) -> None:
    urdf = urdf_with(tmp_path, '<joint name="joint1"', f'<joint name="{joint}"')
    line = refused(tmp_path, scene(tmp_path, urdf=urdf), capfd)
    assert "scene.toml [arm1] urdf: joint name: " in line and "is refused" in line, line


def test_tool_frame_and_locked_joint_names_are_checked(tmp_path: Path,
                                                       capfd: pytest.CaptureFixture[str]
                                                       ) -> None:
    bad_frame = scene(tmp_path, ('tool_frame = "tool"', 'tool_frame = "tool\\n"'))
    assert "[arm1] tool_frame: 'tool\\n' is refused" in refused(tmp_path, bad_frame, capfd)
    bad_lock = scene(tmp_path, (Q_REST, Q_REST + '\nlocked_joints = { "j*/1" = 0.0 }'))
    assert "[arm1] locked_joints name: 'j*/1' is refused" in refused(tmp_path, bad_lock, capfd)


@pytest.mark.parametrize("file_name", ["a*b.toml", "x\u00e9.toml", "a$(b).toml", "a\\b.toml"])
def test_config_file_name_is_checked(file_name: str, tmp_path: Path,
                                     capfd: pytest.CaptureFixture[str]) -> None:
    """The config's file name goes into every stamp (a comment) and its command line."""
    path = scene(tmp_path, name=file_name)
    assert "config file name: " in refused(tmp_path, path, capfd)


def test_urdf_file_name_is_checked(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    """A URDF's file name goes into a comment of the generated header."""
    urdf = tmp_path / "arm*9.urdf"
    urdf.write_text(ARM9.read_text())
    line = refused(tmp_path, scene(tmp_path, urdf=urdf), capfd)
    assert "[arm1] urdf: file name: 'arm*9.urdf' is refused" in line


def test_a_file_name_with_a_space_is_quoted_in_the_stamp(tmp_path: Path) -> None:
    path = scene(tmp_path, name="my scene.toml")
    files = render_tree(load_config(path), command=None)
    assert "--config 'my scene.toml'" in files["nnvsic_model.h"]


def test_object_label_and_name_are_checked(tmp_path: Path) -> None:
    from modelgen.config import ConfigError, load_object_file

    good = '[objects.{name}]\nsize = [0.1, 0.2, 0.1]\nstiffness = 1000.0\nmass = 0.1\n'
    path = tmp_path / "objects.toml"
    path.write_text(good.format(name="ball") + 'label = "Ball | x"\n')
    with pytest.raises(ConfigError, match=r"label: 'Ball \| x' is refused"):
        load_object_file(path)
    path.write_text(good.format(name='"ball\\n"'))
    with pytest.raises(ConfigError, match=r"\[objects\.'ball\\n'\]: a name starts"):
        load_object_file(path)
    path.write_text(good.format(name="ball") + 'label = "Ball (soft), 20 cm"\n')
    assert load_object_file(path)["ball"].label == "Ball (soft), 20 cm"


# --- the backstop: a rendered tree is scanned before anything is written --------------------

@pytest.fixture(scope="module")
def default_scene() -> Scene:
    cfg = load_config()
    return cfg, build_scene(cfg)


@pytest.mark.parametrize("name", ["x\n$(shell touch MARKER)", "x */ int evil; /*", 'x" "y',
                                  "x\\", "szene-\u00fc"])
def test_backstop_refuses_a_name_that_bypassed_the_config(
        name: str, default_scene: Scene) -> None:
    cfg, arms = default_scene
    bad = dataclasses.replace(cfg, scene=dataclasses.replace(cfg.scene, name=name))
    with pytest.raises(NnvsicError, match="refusing to write the generated tree"):
        render_tree(bad, arms)


@pytest.mark.parametrize("value", [float("nan"), float("inf"), 1e39])
def test_backstop_refuses_nonfinite_and_float32_overflowing_constants(
        value: float, default_scene: Scene, monkeypatch: pytest.MonkeyPatch) -> None:
    """With the range check out of the way, the scan of what is emitted refuses the value."""
    import modelgen.export.generate as gen

    cfg, arms = default_scene
    hic = dataclasses.replace(cfg.hic, K=(value,) * 6)
    with pytest.raises(NnvsicError, match="the scene's parameter hic_K must be"):
        render_tree(dataclasses.replace(cfg, hic=hic), arms)  # the range table, first
    monkeypatch.setattr(gen, "check_params", lambda lay, rt: "")
    with pytest.raises(NnvsicError, match=r"nnvsic_params\.c:\d+: (a NaN|the literal)"):
        render_tree(dataclasses.replace(cfg, hic=hic), arms)


def test_an_exported_package_is_scanned_too(default_scene: Scene,
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    """The package's C files (renamed generated code and runtime copies) get the same scan."""
    import modelgen.export.generate as gen
    from modelgen.export.package import package_files

    cfg, _ = default_scene
    monkeypatch.setattr(gen, "check_emitted", lambda files: None)  # render_tree's own scan
    monkeypatch.setattr(gen, "check_params", lambda lay, rt: "")  # and its range check
    bad = dataclasses.replace(cfg, hic=dataclasses.replace(cfg.hic, K=(float("nan"),) * 6))
    with pytest.raises(NnvsicError, match=r"src/nnvsic_params\.c:\d+: a NaN"):
        package_files(bad, methods=["cic"])


def test_backstop_refuses_an_int_beyond_int32(default_scene: Scene,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    import modelgen.export.generate as gen

    cfg, arms = default_scene
    safety = dataclasses.replace(cfg.safety, stale_cycles=2**31)
    with pytest.raises(NnvsicError, match="stale_cycles"):
        render_tree(dataclasses.replace(cfg, safety=safety), arms)  # the range table, first
    monkeypatch.setattr(gen, "check_params", lambda lay, rt: "")
    with pytest.raises(NnvsicError, match="does not fit the C type int32_t"):
        render_tree(dataclasses.replace(cfg, safety=safety), arms)


def test_scanners_accept_the_committed_tree_and_find_each_problem() -> None:
    gen = Path(__file__).resolve().parents[1] / "generated"
    files = {p.name: p.read_text() for p in gen.iterdir()}
    check_emitted(files)

    def c(text: str) -> str:
        return c_text_problem("a.c", text) or ""

    assert c("/* a /* b */\n") == "a.c:1: a comment holds '/*'"
    assert c("int x;\n/* open\n").endswith("a comment does not close")
    assert "code follows a comment" in c("/* a */ int x;\n")
    assert "not one plain string" in c('#define N "a" "b"\n')
    assert "not one plain string" in c('#define N "a\\\\"\n')
    assert "outside printable ASCII" in c('const char *s = "sz\u00fc";\n')
    assert "does not close" in c('const char *s = "open;\nint x;\n')
    assert "NaN or infinite" in c("x = casadi_inf;\n")
    assert "float32 range" in c("x = 3.5e+38;\n")
    assert c_text_problem("a.c", "x = 3.4e+38; /* nan inf */\n") is None
    assert "plain assignment" in (mk_text_problem("a.mk", "# x\n$(shell touch y)\n") or "")
    assert mk_text_problem("a.mk", "# c\\\nX := y\n") is not None
    assert mk_text_problem("a.mk", "# c\n\nX := a.c b.c\n") is None


# --- item 4: values the generator cannot turn into correct C ---------------------------------

def test_an_integer_beyond_int32_is_refused(tmp_path: Path,
                                            capfd: pytest.CaptureFixture[str]) -> None:
    path = scene(tmp_path, extra="\n[safety]\nstale_cycles = 10000000000\n")
    assert "stale_cycles: must fit a 32-bit C int" in refused(tmp_path, path, capfd)
    ok = scene(tmp_path, extra="\n[safety]\nstale_cycles = 2147483647\n")
    assert load_config(ok).safety.stale_cycles == 2**31 - 1


@pytest.mark.parametrize("sign", ["0.5", "0.0", "-0.99", "2.0"])
def test_ft_sign_is_plus_or_minus_one_as_in_c(sign: str, tmp_path: Path,
                                              capfd: pytest.CaptureFixture[str]) -> None:
    path = scene(tmp_path, ('tool_frame = "tool"', f'tool_frame = "tool"\nft_sign = {sign}'))
    assert "[arm1] ft_sign: must be one of -1, 1" in refused(tmp_path, path, capfd)


def test_ft_sign_minus_one_is_accepted(tmp_path: Path) -> None:
    path = scene(tmp_path, ('tool_frame = "tool"', 'tool_frame = "tool"\nft_sign = -1'))
    assert load_config(path).arms[0].ft_sign == -1.0


@pytest.mark.parametrize("value, expected", [
    ("nan", "locked_joints.joint1: must be finite, got nan"),
    ("inf", "locked_joints.joint1: must be finite, got inf"),
    ("3.0", "locked_joints: joint1 = 3 is outside the limits [-2.967, 2.967]"),
])
def test_locked_joint_values_are_checked(value: str, expected: str, tmp_path: Path,
                                         capfd: pytest.CaptureFixture[str]) -> None:
    rest8 = "q_rest = [0.0, 0.0, 1.1491, 0.0, 1.3468, 0.0, -0.9251, 0.0]"
    path = scene(tmp_path, (Q_REST, f"{rest8}\nlocked_joints = {{ joint1 = {value} }}"))
    assert expected in refused(tmp_path, path, capfd)


def test_a_zero_joint_axis_is_one_line(tmp_path: Path, capfd: pytest.CaptureFixture[str]
                                       ) -> None:
    urdf = urdf_with(tmp_path, '<axis xyz="0 1 0"/>', '<axis xyz="0 0 0"/>')
    line = refused(tmp_path, scene(tmp_path, urdf=urdf), capfd)
    assert "urdf: joint 'joint2' has a zero or undefined axis (0 0 0)" in line


def test_a_urdf_without_an_actuated_joint_is_one_line(tmp_path: Path,
                                                      capfd: pytest.CaptureFixture[str]
                                                      ) -> None:
    urdf = tmp_path / "fixed.urdf"
    urdf.write_text('<robot name="r"><link name="base"/><link name="tool"/><joint name="j" '
                    'type="fixed"><parent link="base"/><child link="tool"/></joint></robot>')
    line = refused(tmp_path, scene(tmp_path, urdf=urdf), capfd)
    assert "fixed.urdf has no actuated joint" in line
    locks = ", ".join(f"joint{i} = 0.0" for i in range(1, 10))
    path = scene(tmp_path, (Q_REST, f"q_rest = []\nlocked_joints = {{ {locks} }}"))
    assert "has no actuated joint once 9 locked joints are removed" in refused(
        tmp_path, path, capfd)


@pytest.mark.parametrize("text, expected", [
    ('<robot name="r"><link name="base"', "XML_ERROR_PARSING_ELEMENT"),
    ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
     '<parent link="a"/><child link="b"/></joint></robot>', "does not specify limits"),
    ("not xml at all", "cannot parse bad.urdf"),
])
def test_a_malformed_urdf_is_one_line(text: str, expected: str, tmp_path: Path,
                                      capfd: pytest.CaptureFixture[str]) -> None:
    """The 3 to 7 lines urdfdom prints on fd 2 itself are captured into the message."""
    urdf = tmp_path / "bad.urdf"
    urdf.write_text(text)
    line = refused(tmp_path, scene(tmp_path, urdf=urdf), capfd)
    assert "[arm1] urdf: cannot parse bad.urdf: " in line and expected in line, line


@pytest.mark.parametrize("edit", [("f_d = 40.0", "f_d = 1e300"), ("K = 700.0", "K = 1e300"),
                                  ("M = 300.0", "M = 2e9"), ("mass_estimate = 0.3",
                                                             "mass_estimate = 1.5e9")])
def test_huge_values_are_refused_with_the_documented_bound(
        edit: tuple[str, str], tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    path = scene(tmp_path, edit)
    assert f"must be at most {MAX_MAGNITUDE:g} in magnitude" in refused(tmp_path, path, capfd)


@pytest.mark.parametrize("edit", [("f_d = 40.0", f"f_d = {MAX_MAGNITUDE!r}"),
                                  ("K = 700.0", f"K = {MAX_MAGNITUDE!r}")])
def test_values_at_the_bound_do_not_make_every_cycle_fail(edit: tuple[str, str],
                                                          tmp_path: Path) -> None:
    """At MAX_MAGNITUDE the cycle still evaluates (no NNVSIC_E_EVAL, in the Python twin)."""
    from modelgen.contract import STATUS
    from modelgen.reference.controller import ReferenceController

    ctrl = ReferenceController.from_config(scene(tmp_path, edit), method="nnvsic")
    q1, q2 = ctrl.arms[0].q_rest, ctrl.arms[1].q_rest
    x, z = np.array(ctrl.cfg.object.pose0), np.zeros(6)
    w = np.array([0.0, 20.0, 0.0, 0.0, 0.0, 0.0])
    statuses = {ctrl.step(q1, q2, w, w, x, z, z).status for _ in range(10)}
    assert STATUS["NNVSIC_E_EVAL"] not in statuses, statuses
