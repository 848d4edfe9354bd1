"""robot.foot_radius_m: the round feet's radius, their lowest point kept (bipedcli/robot/model.py)."""

import numpy as np
import pytest

from bipedcli.infra.errors import BipedError
from bipedcli.robot.model import Biped, build_model
from bipedcli.settings.config import load_config


def _bot(*sets, path=None):
    cfg = load_config(path, list(sets))
    return Biped(build_model(cfg.robot, pd=cfg.pd))


@pytest.mark.parametrize("radius", [0.01, 0.05, 0.1])
def test_foot_radius_changes_the_sphere_and_keeps_the_lowest_point(radius):
    ref, bot = _bot("robot.foot_radius_m=null"), _bot(f"robot.foot_radius_m={radius}")
    for foot in ref.desc.feet:
        assert bot.model.geom(foot).size[0] == pytest.approx(radius)
        assert ref.model.geom(foot).size[0] == pytest.approx(0.02)  # null: the model's own
        assert bot.model.site(foot).size[0] > radius  # the touch sensor's volume holds the sphere
    ref.set_posture(0.0, 0.0, 0.0, 0.0)
    bot.set_posture(0.0, 0.0, 0.0, 0.0)
    assert bot.torso_pose[1] == pytest.approx(ref.torso_pose[1], abs=1e-9)  # straight legs: the same length
    # a tilted shank rolls on the sphere: its lowest point is (R - 0.02)(1 - cos tilt) higher than the point foot's
    ref.set_posture(0.3, 0.0, 0.3, 0.0)
    bot.set_posture(0.3, 0.0, 0.3, 0.0)
    assert bot.torso_pose[1] - ref.torso_pose[1] == pytest.approx((radius - 0.02) * (1 - np.cos(0.3)), abs=1e-6)


def test_foot_radius_refuses_a_foot_that_is_not_a_sphere():
    with pytest.raises(BipedError, match="not a sphere"):
        _bot("robot.foot_radius_m=0.05", path="biped7.yaml")
