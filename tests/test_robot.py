"""The robot model (named accessors, what an MJCF must provide) and a diverging simulation."""

import json
import math
import re

import mujoco
import numpy as np
import pytest
from conftest import bundled_weights
from typer.testing import CliRunner

import bipedcli.sim.loop as simulation
from bipedcli.cli.app import app
from bipedcli.infra.errors import BipedError
from bipedcli.robot.model import DEFAULT_MODEL, Biped, build_model
from bipedcli.settings.config import load_config
from bipedcli.settings.robot_section import RobotConfig
from bipedcli.sim.loop import WalkSimulation

runner = CliRunner()


@pytest.fixture(scope="module")
def weights():
    cfg = load_config()
    return bundled_weights(cfg)


def _model_without(tmp_path, *patterns):
    xml = DEFAULT_MODEL.read_text()
    for p in patterns:
        xml, n = re.subn(p, "", xml)
        assert n, p
    path = tmp_path / "biped.xml"
    path.write_text(xml)
    return RobotConfig(model=str(path))


def test_accessors_read_by_name():
    bot = Biped(build_model(RobotConfig()))
    m, d = bot.model, bot.data
    bot.set_posture(0.3, 0.2, -0.25, 0.1, pitch=0.05)
    for i, name in enumerate(("hip_l", "knee_l", "hip_r", "knee_r")):
        assert bot.joint_angles[i] == d.qpos[m.jnt_qposadr[m.joint(name).id]]
    assert bot.joint_angles.tolist() == pytest.approx([0.3, 0.2, -0.25, 0.1])
    assert bot.torso_pose[2] == pytest.approx(0.05)
    assert bot.torso_pose[1] == d.qpos[m.jnt_qposadr[m.joint("rootz").id]]
    # the lowest foot touches the ground
    feet = bot.foot_positions()
    assert feet.shape == (2, 2) and min(feet[:, 1]) == pytest.approx(m.geom("foot_l").size[0], abs=1e-9)
    assert bot.touch_forces().shape == (2,)


def test_physics_reads_and_writes_the_state_by_name():
    """robot/physics.Physics: the torso, a joint by leg and kind, the feet and the forces from outside, each
    the MJCF's own address (looked up here by the joint's, site's and body's names)."""
    from bipedcli.robot.physics import Physics

    bot = Biped(build_model(RobotConfig()))
    m, d = bot.model, bot.data
    bot.set_posture(0.3, 0.2, -0.25, 0.1, pitch=0.05)
    d.qvel[m.jnt_dofadr[m.joint("rootx").id]] = 0.7
    mujoco.mj_forward(m, d)
    ph = Physics(bot, z0=0.25)
    adr = {n: m.jnt_qposadr[m.joint(n).id] for n in ("rootx", "rootz", "rooty", "knee_r")}
    assert ph.torso_x == d.qpos[adr["rootx"]] and ph.torso_pitch == pytest.approx(0.05)
    assert ph.torso_z == d.qpos[adr["rootz"]] + 0.25 and ph.torso_vx == 0.7
    assert ph.joint_q("R", "knee") == d.qpos[adr["knee_r"]] == pytest.approx(0.1)
    assert ph.joint_qd("L", "hip") == d.qvel[m.jnt_dofadr[m.joint("hip_l").id]]
    with pytest.raises(KeyError, match="no ankle joint on leg L"):
        ph.joint_q("L", "ankle")
    assert ph.foot_x(1) == d.site_xpos[m.site("foot_r").id, 0]
    assert ph.foot_force(0) == d.sensordata[m.sensor_adr[m.sensor("foot_l").id]]
    shank = ph.foot_body(1)
    assert shank == m.geom_bodyid[m.geom("foot_r").id] and m.body(shank).name != "torso"
    ph.set_torso_force(-4.0)
    ph.apply_wrench(shank, [1, 2, 3, 4, 5, 6])
    assert d.xfrc_applied[m.body("torso").id].tolist() == [-4.0, 0, 0, 0, 0, 0]
    assert d.xfrc_applied[shank].tolist() == [1, 2, 3, 4, 5, 6]
    ph.clear_wrench(shank)
    assert not d.xfrc_applied[shank].any() and d.xfrc_applied.any()
    ph.clear_forces()
    assert not d.xfrc_applied.any()


def test_a_foot_without_touch_sensor_gets_one_on_its_site(tmp_path):
    # a foot given as a geom (and site) only: its touch sensor is added at build time (robot/feet.py, issue 27)
    cfg = _model_without(tmp_path, r'<touch name="foot_l"[^>]*/>')
    m = build_model(cfg)
    i = m.sensor("foot_l").id
    assert m.sensor_type[i] == mujoco.mjtSensor.mjSENS_TOUCH and m.sensor_objid[i] == m.site("foot_l").id


def test_missing_foot_is_named(tmp_path):
    cfg = _model_without(tmp_path, r'<touch name="foot_l"[^>]*/>', r'<site name="foot_l"[^>]*/>',
                         r'<geom name="foot_l"[^>]*/>')
    with pytest.raises(BipedError, match=r"touch sensor 'foot_l'") as e:
        build_model(cfg)
    assert "foot_r" not in str(e.value) and "geom 'foot_l'" in str(e.value)


def test_missing_actuators_are_all_named(tmp_path):
    cfg = _model_without(tmp_path, r'<general name="knee_r"[^>]*/>', r'<general name="hip_l"[^>]*/>',
                         r'<touch name="foot_r"[^>]*/>', r'<site name="foot_r"[^>]*/>', r'<geom name="foot_r"[^>]*/>')
    with pytest.raises(BipedError) as e:
        build_model(cfg)
    msg = str(e.value)
    assert "actuator 'hip_l'" in msg and "actuator 'knee_r'" in msg and "touch sensor 'foot_r'" in msg


@pytest.mark.slow
def test_missing_parts_through_the_cli_are_a_clean_error(tmp_path):
    # a foot without a touch sensor gets one at build time (issue 27): a foot without its geom is what is missing
    cfg = _model_without(tmp_path, r'(?s)<sensor>.*?</sensor>', r'<site name="foot_l"[^>]*/>', r'<geom name="foot_l"[^>]*/>')
    res = runner.invoke(app, ["walk", "--duration", "1", "--set", f"robot.model={cfg.model}",
                              "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and "geom 'foot_l'" in res.output and "Traceback" not in res.output


def test_biped_refuses_a_compiled_model_without_sensors(tmp_path):
    import mujoco

    xml = re.sub(r"(?s)<sensor>.*?</sensor>", "", DEFAULT_MODEL.read_text())
    with pytest.raises(BipedError, match="touch sensor 'foot_l', touch sensor 'foot_r'"):
        Biped(mujoco.MjModel.from_xml_string(xml))


# --------------------------------------------------------------------------- a diverging simulation
@pytest.fixture(params=["c", "python"])
def path(request, monkeypatch, tmp_path):
    """Both implementations of the loop (MuJoCo writes MUJOCO_LOG.TXT on its warnings: in tmp_path)."""
    monkeypatch.chdir(tmp_path)
    if request.param == "c":
        if simulation.KERNEL is None:
            pytest.skip("the C kernel is not built")
    return request.param


def _huge_gain_config():
    """kp_hip = 1e12, past the config's bound (which refuses it), to make the physics blow up."""
    cfg = load_config()
    cfg.pd = cfg.pd.model_copy(update={"kp_hip": 1e12})
    return cfg


def test_huge_gain_diverges_and_is_a_fall(weights, path):
    """kp_hip = 1e12: MuJoCo finds a bad acceleration (and resets mjData): fell, 'diverged'."""
    sim = WalkSimulation(_huge_gain_config(), weights, step=path)
    sim.run(3.0)
    assert sim.fell and sim.fall_reason == "diverged" and sim.fall_time < 0.01
    assert sim.time == pytest.approx(sim.fall_time)  # it stopped there


def test_nan_target_diverges_and_is_a_fall(weights, path):
    sim = WalkSimulation(load_config(), weights, step=path)
    sim.run(3.0)
    assert sim.cpg_on and not sim.fell
    t = sim.time
    y = list(sim.ctrl.y)
    y[1] = math.nan  # a non-finite desired angle
    sim.ctrl.y = y
    sim.run(2.0)
    assert sim.fell and sim.fall_reason == "diverged" and sim.fall_time == pytest.approx(t + sim.dt)


def test_non_finite_cpg_phase_diverges(weights, path):
    sim = WalkSimulation(load_config(), weights, step=path)
    sim.run(3.0)
    sim.ctrl.omega_ref = math.inf
    sim.run(1.0)
    assert sim.fell and sim.fall_reason == "diverged"


@pytest.mark.slow
def test_diverged_walk_never_reports_success(tmp_path, weights):
    """The walk stage's summary of a run that blew up says fell/diverged, with finite numbers; the
    CLI refuses such a gain outright."""
    from bipedcli.runs.stages import walk_stage

    out = tmp_path / "w"
    walk_stage(_huge_gain_config(), weights, {}, out)
    s = json.loads((out / "summary.json").read_text())
    assert s["fell"] is True and s["fall_reason"] == "diverged"
    assert np.isfinite(s["sim_time_s"])
    res = runner.invoke(app, ["walk", "--duration", "2", "--set", "pd.kp_hip=1e12", "--out", str(tmp_path / "c")])
    assert res.exit_code == 2 and "pd.kp_hip" in res.output and not (tmp_path / "c").exists()


def test_mujocos_warnings_go_to_stderr_not_to_a_log_file_in_the_current_folder(tmp_path, monkeypatch, caplog):
    import mujoco

    import bipedcli.robot.model  # noqa: F401  (installs the handler)

    monkeypatch.chdir(tmp_path)
    m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><joint name='j' type='hinge'/><geom size='.1'/>"
                                       "</body></worldbody><actuator><motor joint='j'/></actuator></mujoco>")
    d = mujoco.MjData(m)
    d.ctrl[0] = float("nan")
    with caplog.at_level("WARNING", logger="bipedcli.mujoco"):
        mujoco.mj_step(m, d)
    assert "Nan, Inf or huge value in CTRL" in caplog.text
    assert list(tmp_path.iterdir()) == []  # no MUJOCO_LOG.TXT
