"""The robot description (bipedcli/robot/description.py): derived from the MJCF, one place for the joints."""

import re

import mujoco
import numpy as np
import pytest

from bipedcli.core.controller import PAPER_LAYOUT
from bipedcli.core.oscillators import REFERENCE_OFFSETS, C, coupling_matrix
from bipedcli.infra.errors import BipedError
from bipedcli.robot.description import (
    LEGS_TEXT,
    default_description,
    describe,
    parse_legs,
)
from bipedcli.robot.model import DEFAULT_MODEL, Biped, build_model, describe_config
from bipedcli.settings.robot_section import PDConfig, RobotConfig

FIVE_LINK = "L: hip=hip_l knee=knee_l foot=foot_l; R: hip=hip_r knee=knee_r foot=foot_r"


def test_the_bundled_model_describes_the_five_link_biped():
    d = default_description()
    assert d.joint_names == ("hip_l", "knee_l", "hip_r", "knee_r")
    assert d.labels == ("L_HIP", "L_KNEE", "R_HIP", "R_KNEE") and d.kinds == ("hip", "knee", "hip", "knee")
    assert d.feet == ("foot_l", "foot_r") and d.root == ("rootx", "rootz", "rooty") and d.torso == "torso"
    assert np.array_equal(d.coupling, C)  # eq 11 generalised = today's 4x4 matrix
    assert np.array_equal(d.offsets, REFERENCE_OFFSETS)
    assert d.leg_of == PAPER_LAYOUT.leg_of and d.kinds == PAPER_LAYOUT.kinds
    cols = d.log_columns
    assert cols[:8] == ("time_s", "cpg_on", "phi_ref", "omega_ref", "phi_L_HIP", "phi_L_KNEE", "phi_R_HIP",
                        "phi_R_KNEE") and len(cols) == 28
    assert cols[-8:] == ("touch_L", "touch_R", "contact_L", "contact_R", "torso_x", "torso_z", "torso_pitch",
                         "push_n")


def test_gains_go_by_kind():
    kp, kd = default_description().gains(PDConfig(kp_hip=1.0, kd_hip=2.0, kp_knee=3.0, kd_knee=4.0))
    assert kp == [1.0, 3.0, 1.0, 3.0] and kd == [2.0, 4.0, 2.0, 4.0]


def test_coupling_of_three_joints_per_leg():
    c = coupling_matrix((0, 0, 0, 1, 1, 1))
    assert c.shape == (6, 6) and np.all(np.diag(c) == 0) and c[0, 2] == 1 and c[2, 3] == -1
    assert np.array_equal(c, c.T)


def test_the_convention_without_the_text_matches_the_text():
    xml = re.sub(r"(?s)<custom>.*?</custom>", "", DEFAULT_MODEL.read_text())
    assert describe(mujoco.MjModel.from_xml_string(xml)) == default_description()


def test_robot_legs_in_the_config_replaces_the_model_text():
    swapped = "L: hip=hip_r knee=knee_r foot=foot_r; R: hip=hip_l knee=knee_l foot=foot_l"
    bot = Biped(build_model(RobotConfig(legs=swapped)))
    assert bot.desc.joint_names == ("hip_r", "knee_r", "hip_l", "knee_l")
    assert describe_config(RobotConfig(legs=swapped)) == bot.desc
    assert describe_config(RobotConfig(legs=FIVE_LINK)) == default_description()


@pytest.mark.parametrize("text, what", [
    ("L: hip=hip_l knee=knee_l foot=foot_l", "1 leg"),
    ("L: hip=hip_l elbow=x foot=foot_l; R: hip=hip_r foot=foot_r", "unknown joint kind 'elbow'"),
    ("L: hip=hip_l knee=knee_l; R: hip=hip_r knee=knee_r foot=foot_r", "no foot"),
    ("L hip=hip_l; R: hip=hip_r foot=foot_r", "cannot read"),
])
def test_malformed_legs_are_one_line_errors(text, what):
    with pytest.raises(BipedError, match=what):
        parse_legs(text)
    with pytest.raises(BipedError, match=what) as e:
        build_model(RobotConfig(legs=text))
    assert "\n" not in str(e.value)


def test_a_joint_named_in_the_legs_but_missing_is_named(tmp_path):
    with pytest.raises(BipedError, match="has no joint 'ankle_l'|no joint 'knee_x'"):
        build_model(RobotConfig(legs=FIVE_LINK.replace("knee=knee_l", "knee=knee_x")))


def test_the_legs_text_name():
    assert LEGS_TEXT in DEFAULT_MODEL.read_text()


def test_step_is_a_parameter():
    from bipedcli.sim import loop

    with pytest.raises(ValueError):
        loop.WalkSimulation.step_impl.fset(object.__new__(loop.WalkSimulation), "fortran")
    if loop.KERNEL is None:
        with pytest.raises(BipedError, match="C kernel"):
            loop.WalkSimulation.step_impl.fset(object.__new__(loop.WalkSimulation), "c")


def _renamed_model(tmp_path):
    """biped5.xml with its leg joints, actuators, feet and torso renamed, and its legs text to match."""
    xml = DEFAULT_MODEL.read_text()
    for old, new in (("hip_l", "lh"), ("knee_l", "lk"), ("hip_r", "rh"), ("knee_r", "rk"), ("foot_l", "lf"),
                     ("foot_r", "rf"), ("rootx", "bx"), ("rootz", "bz"), ("rooty", "bp")):
        xml = re.sub(rf'"{old}"', f'"{new}"', xml)
        xml = re.sub(rf"\b{old}\b", new, xml)
    path = tmp_path / "renamed.xml"
    path.write_text(xml)
    return path


@pytest.mark.slow
def test_a_robot_with_other_names_walks_the_same(tmp_path):
    """The joints are found from the model's description: other names, the same walk, in C and in Python."""
    from conftest import BUNDLED_DEMO

    from bipedcli.inputs.demonstration import load_demonstration
    from bipedcli.inputs.learn import learn
    from bipedcli.settings.config import load_config
    from bipedcli.sim.loop import KERNEL, WalkSimulation

    path = _renamed_model(tmp_path)
    cfg = load_config()
    weights = learn(cfg, load_demonstration(BUNDLED_DEMO, cfg.demo)).weights
    other = load_config(None, [f"robot.model={path}"])
    assert describe_config(other.robot).joint_names == ("lh", "lk", "rh", "rk")
    logs = []
    for c, step in ((cfg, None), (other, "python"), (other, "c" if KERNEL is not None else "python")):
        sim = WalkSimulation(c, weights, step=step)
        sim.run(3.0, log_every=5)
        assert sim.columns == list(default_description().log_columns)
        logs.append(sim.log_array())
    assert all(np.array_equal(logs[0], x, equal_nan=True) for x in logs[1:])
