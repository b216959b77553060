"""Scene configs: the shipped ones load; each kind of mistake fails with one line naming it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from modelgen.config import DATA_DIR, DEFAULT_CONFIG, load_config
from modelgen.errors import ConfigError
from modelgen.robots import build_scene

DEFAULT_TEXT = DEFAULT_CONFIG.read_text()

FLOATING_URDF = """<?xml version="1.0"?>
<robot name="floater">
  <link name="world"/><link name="body"/>
  <joint name="free" type="floating"><parent link="world"/><child link="body"/></joint>
</robot>
"""


def _edit(old: str, new: str) -> str:
    assert old in DEFAULT_TEXT, old
    return DEFAULT_TEXT.replace(old, new, 1)


BAD_CONFIGS = {
    "unknown key": (_edit('tool_frame = "tool"', 'tool_fram = "tool"'),
                    "[arm1]: unknown key 'tool_fram'"),
    "wrong type": (_edit("M = 300.0", 'M = "heavy"'), "[hic] M: expected a list of numbers"),
    "wrong length": (_edit("M = 300.0", "M = [1.0, 2.0]"), "[hic] M: expected 6 numbers, got 2"),
    "negative": (_edit("B = 3000.0", "B = -3000.0"), "[cic] B: must be >= 0.0, got -3000.0"),
    "bad choice": (_edit("n_nodes = 8", 'n_nodes = 8\nwavelet = "haar"'),
                   "[nnvsic] wavelet: must be one of mexican_hat, morlet, got 'haar'"),
    "int expected": (_edit("n_nodes = 8", "n_nodes = 8.5"),
                     "[nnvsic] n_nodes: expected an integer"),
    "malformed": (DEFAULT_TEXT + "\n[hic\n", "malformed TOML"),
    "unknown table": (DEFAULT_TEXT + "\n[gripper]\nforce = 1.0\n", "unknown table [gripper]"),
    "missing table": (DEFAULT_TEXT.split("[arm2]")[0], "missing table [arm2]"),
    "missing field": (_edit('tool_frame = "tool"\n', ""), "[arm1] tool_frame: missing (required)"),
    "missing urdf": (_edit('"package:nnvsic_arm9.urdf"', '"no_such_arm.urdf"'),
                     "[arm1] urdf: URDF file not found"),
    "unknown frame": (_edit('tool_frame = "tool"', 'tool_frame = "gripper_tip"'),
                      "[arm1] tool_frame: 'gripper_tip' is not a frame of nnvsic_arm9.urdf"),
    "base out of reach": (_edit("xyz = [0.0, -0.6, 0.3]", "xyz = [0.0, -3.0, 0.3]"),
                          "[arm1] base: the initial grasp point is"),
    "q_rest length": (_edit("q_rest = [0.0, 0.0, 0.0, 1.1491", "q_rest = [0.0, 0.0, 1.1491"),
                      "[arm1] q_rest: expected 9 values"),
    "q_rest limits": (_edit("q_rest = [0.0, 0.0, 0.0, 1.1491", "q_rest = [0.0, 0.0, 0.0, 3.5"),
                      "[arm1] q_rest[3]: 3.5 is outside the limits"),
    "unknown locked joint": (_edit('tool_frame = "tool"\n',
                                   'tool_frame = "tool"\nlocked_joints = { finger = 0.0 }\n'),
                             "[arm1] locked_joints: 'finger' is not a joint"),
    "dt out of range": (_edit("dt = 0.005", "dt = 0.0"), "[scene] dt: must be >= 1e-05"),
    "nan": (_edit("f_d = 40.0", "f_d = nan"), "[force] f_d: must be finite"),
}


def test_shipped_configs_load() -> None:
    for name in ("default.toml", "panda.toml"):
        cfg = load_config(DATA_DIR / "configs" / name)
        arms = build_scene(cfg)
        assert arms[0].n == arms[1].n == (9 if name == "default.toml" else 7)
    cfg = load_config()
    assert cfg.nnvsic.B == 4600.0 and cfg.hic.K == (700.0,) * 6 and cfg.force.f_d == 40.0


def test_defaults_fill_left_out_tables(tmp_path: Path) -> None:
    text = DEFAULT_TEXT.split("[object]")[0]  # arms only: everything else takes the defaults
    path = tmp_path / "minimal.toml"
    path.write_text(text)
    cfg = load_config(path)
    assert (cfg.vdic.B, cfg.vdic.sigma, cfg.vsic.lam, cfg.nnvsic.beta2) == (3500.0, 0.08, 0.05, 1.2)


@pytest.mark.parametrize("case", sorted(BAD_CONFIGS))
def test_bad_config_names_the_field(case: str, tmp_path: Path) -> None:
    text, expected = BAD_CONFIGS[case]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        build_scene(load_config(path))
    msg = str(err.value)
    assert expected in msg
    assert msg.startswith("bad.toml") or "URDF file not found" in msg
    assert "\n" not in msg


def test_unsupported_joint_type(tmp_path: Path) -> None:
    (tmp_path / "floater.urdf").write_text(FLOATING_URDF)
    path = tmp_path / "bad.toml"
    path.write_text(_edit('"package:nnvsic_arm9.urdf"', '"floater.urdf"'))
    with pytest.raises(ConfigError, match="of type JointModelFreeFlyer is not supported"):
        build_scene(load_config(path))


def test_missing_config_file() -> None:
    with pytest.raises(ConfigError, match="config file not found: /nonexistent.toml"):
        load_config("/nonexistent.toml")


@pytest.mark.parametrize("case", ["unknown key", "missing urdf", "base out of reach"])
def test_cli_prints_one_line_and_fails(case: str, tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(BAD_CONFIGS[case][0])
    proc = subprocess.run([sys.executable, "-m", "modelgen.cli", "generate", "--config",
                           str(path), "--out", str(tmp_path / "gen")],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("nnvsic: error: bad.toml"), proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "gen").exists()  # nothing written


def test_config_reference_doc_is_current() -> None:
    from modelgen.config import reference_markdown

    doc = Path(__file__).resolve().parents[1] / "docs" / "config.md"
    assert doc.read_text() == reference_markdown(), "docs/config.md is stale: run `make docs`"
