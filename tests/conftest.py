"""Shared fixtures: the robot zoo (scene configs for arms of example-robot-data and others)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from modelgen.config import DATA_DIR, resolve_urdf

TESTS_DIR = Path(__file__).resolve().parent


@dataclass(frozen=True)
class ZooRobot:
    """One arm to put in a two-arm test scene: URDF source, tool frame, locked joints."""

    name: str
    urdf: str
    tool_frame: str
    locked: dict[str, float] = field(default_factory=dict)


ZOO = (
    ZooRobot("arm9", "package:nnvsic_arm9.urdf", "tool"),
    ZooRobot("panda", "example-robot-data:panda_description/urdf/panda.urdf", "panda_hand_tcp",
             {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.03}),
    ZooRobot("ur5", "example-robot-data:ur_description/urdf/ur5_robot.urdf", "tool0"),
    ZooRobot("kinova", "example-robot-data:kinova_description/robots/kinova.urdf",
             "j2s6s200_end_effector"),
    ZooRobot("xarm7", "example-robot-data:xarm_description/urdf/xarm7.urdf", "link_eef"),
    ZooRobot("z1", "example-robot-data:z1_description/urdf/z1.urdf", "gripperMover",
             {"jointGripper": -0.5}),
    ZooRobot("mixed", str(TESTS_DIR / "data" / "mixed_joints.urdf"), "flange"),
)
"""Arms the kinematics must handle: ours, five of example-robot-data, every joint kind."""


def _toml_value(v: object) -> str:
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, str):
        return '"' + v + '"'
    return repr(float(v)) if isinstance(v, float) else repr(v)


def zoo_config_text(robot: ZooRobot) -> str:
    """A two-arm scene of ``robot``: bases 0.9 m apart at 0.6 m height, tool 0.05 m out."""
    path = resolve_urdf(robot.urdf, DATA_DIR, robot.name)
    full = pin.buildModelFromUrdf(str(path))
    q_ref = pin.neutral(full)
    ids = []
    for name, value in robot.locked.items():
        jid = full.getJointId(name)
        q_ref[full.joints[jid].idx_q] = value
        ids.append(jid)
    model = pin.buildReducedModel(full, sorted(ids), q_ref) if ids else full
    lo = np.clip(model.lowerPositionLimit, -3.0, 3.0)
    hi = np.clip(model.upperPositionLimit, -3.0, 3.0)
    q_rest = []
    for j in model.joints[1:]:
        if j.nq == 2:  # continuous
            q_rest.append(0.0)
        else:
            q_rest.append(float(0.5 * (lo[j.idx_q] + hi[j.idx_q])))
    lines = ['[scene]', f'name = "{robot.name}"', ""]
    for k, sign in ((1, -1.0), (2, 1.0)):
        lines += [
            f"[arm{k}]",
            f"urdf = {_toml_value(robot.urdf)}",
            f"tool_frame = {_toml_value(robot.tool_frame)}",
            "base = " + _toml_value({"xyz": [0.05, sign * 0.45, 0.6],
                                     "rpy": [0.0, 0.1, -sign * 1.5707963267948966]}),
            "tool_offset = " + _toml_value({"xyz": [0.0, 0.01, 0.05], "rpy": [0.0, 0.0, 0.3]}),
            f"q_rest = {_toml_value(q_rest)}",
            f"locked_joints = {_toml_value(robot.locked)}",
            "",
        ]
    lines += ["[object]", "pose0 = [0.0, 0.0, 0.8, 0.0, 0.0, 0.0]", "width_estimate = 0.2", ""]
    return "\n".join(lines)


@pytest.fixture(params=ZOO, ids=[r.name for r in ZOO])
def zoo_config(request: pytest.FixtureRequest, tmp_path: Path) -> Path:
    """Path of a two-arm scene config for each robot of the zoo."""
    robot: ZooRobot = request.param
    path = tmp_path / f"{robot.name}.toml"
    path.write_text(zoo_config_text(robot))
    return path
