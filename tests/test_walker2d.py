"""Gymnasium's Walker2d through the pipeline (issue 27): a model read in place from an installed package, torque
motors (the paper's PD computed by the controller, in the Python loop and the C kernel alike), joint signs, feet
that are geoms only, the model's own integrator and step, a free root, and a second outside walker.

Gymnasium is in the test extra; the tests that need it skip only if it is really not installed."""

import math

import mujoco
import numpy as np
import pytest

from bipedcli.infra.errors import BipedError
from bipedcli.robot import model_source
from bipedcli.robot.actuation import motor_ctrl
from bipedcli.robot.feet import contact_normal_force
from bipedcli.robot.model import Biped, build_model, model_path, robot_inputs
from bipedcli.settings.config import load_config

WALKER = "gymnasium:envs/mujoco/assets/walker2d_v5.xml"
needs_gymnasium = pytest.mark.skipif(model_source.package_dir("gymnasium") is None, reason="gymnasium not installed")


def walker(*sets):
    return load_config("walker2d.yaml", list(sets))


@pytest.fixture(scope="module")
def weights():
    from bipedcli.runs.stages import weights_and_inputs

    return weights_and_inputs(None, walker())[0]


# --------------------------------------------------------------------------- the model from its package
@needs_gymnasium
def test_a_package_model_is_read_in_place_from_the_installed_package():
    path = model_path(WALKER)
    assert path.is_file() and path.name == "walker2d_v5.xml"
    assert model_source.package_dir("gymnasium").resolve() in path.parents  # not a copy of ours
    repo = model_path(None).parents[1]
    assert repo not in path.parents
    info = robot_inputs(walker())
    assert info["robot_model_package"] == "gymnasium" and info["robot_model_package_version"]
    assert len(info["robot_model_sha256"]) == 64
    assert info["timestep_s"] == 0.002 and info["integrator"] == "RK4" and info["timestep_source"] == "the model's"
    over = robot_inputs(walker("sim.timestep_s=0.001"))
    assert over["timestep_s"] == 0.001 and "override" in over["timestep_source"]


def test_a_package_that_is_not_installed_is_one_line_with_the_pip_command(monkeypatch):
    with pytest.raises(BipedError, match=r"not installed \(pip install nosuchpkg_xyz\)"):
        model_path("nosuchpkg_xyz:models/a.xml")
    monkeypatch.setattr(model_source, "package_dir", lambda name: None)
    with pytest.raises(BipedError) as exc:
        model_path(WALKER)
    assert "pip install bipedcli[gymnasium]" in str(exc.value) and "\n" not in str(exc.value)


@needs_gymnasium
def test_a_path_that_leaves_the_package_or_is_absent_is_refused():
    with pytest.raises(BipedError, match="leaves the package"):
        model_path("gymnasium:../../etc/passwd")
    with pytest.raises(BipedError, match="no such file"):
        model_path("gymnasium:envs/mujoco/assets/nothing.xml")


# --------------------------------------------------------------------------- what the model brings
@needs_gymnasium
def test_walker2d_is_built_as_it_is_torque_motors_free_root_own_step():
    cfg = walker()
    raw = mujoco.MjModel.from_xml_path(str(model_path(WALKER)))
    bot = Biped(build_model(cfg.robot, cfg.sim.timestep_s, cfg.pd))
    m = bot.model
    assert m.opt.timestep == 0.002 and m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert bot.motor and list(bot.gear) == [100.0] * 6 and list(bot.torque_limit) == [100.0] * 6
    # no boom: the root joints' armature and the torso's inertia are the file's
    for j in ("rootx", "rootz", "rooty"):
        assert m.dof_armature[m.joint(j).dofadr[0]] == raw.dof_armature[raw.joint(j).dofadr[0]]
    t = m.body("torso").id
    assert np.array_equal(m.body_inertia[t], raw.body_inertia[t]) and m.body_mass[t] == raw.body_mass[t]
    assert 20 < m.body_subtreemass[0] < 30  # ~24 kg, density-based masses
    # the model's own actuators and contact untouched
    assert np.array_equal(m.actuator_gear, raw.actuator_gear) and np.array_equal(m.actuator_ctrlrange, raw.actuator_ctrlrange)
    assert m.geom_friction[m.geom("foot_geom").id][0] == raw.geom_friction[raw.geom("foot_geom").id][0]
    # knees flex negative in the model: sign -1; the rest +1
    assert bot.act.sign == [1.0, -1.0, 1.0] * 2 and bot.act.zero == [0.0] * 6


def test_motor_ctrl_is_the_papers_pd_through_sign_and_gear_clipped():
    # tau = kp (y - sign (q - zero)) + kd (yd - sign v); ctrl = sign tau / gear
    c = motor_ctrl(200.0, 10.0, -1.0, 0.0, 100.0, -1.0, 1.0, 0.3, 0.0, -0.25, 0.0)
    assert c == pytest.approx(-1.0 * 200.0 * (0.3 - 0.25) / 100.0)
    assert motor_ctrl(1000.0, 0.0, 1.0, 0.0, 100.0, -1.0, 1.0, 1.0, 0.0, 0.0, 0.0) == 1.0  # clipped
    assert motor_ctrl(1000.0, 0.0, 1.0, 0.0, 100.0, -0.5, 1.0, -1.0, 0.0, 0.0, 0.0) == -0.5
    assert math.isnan(motor_ctrl(1.0, 0.0, 1.0, 0.0, 1.0, -1.0, 1.0, math.nan, 0.0, 0.0, 0.0))


@needs_gymnasium
def test_feet_without_sensors_get_a_touch_that_equals_their_ground_contacts(weights):
    from bipedcli.sim.loop import WalkSimulation

    sim = WalkSimulation(walker(), weights, seed=0, step="python")
    m, d = sim.m, sim.d
    raw = mujoco.MjModel.from_xml_path(str(model_path(WALKER)))
    assert raw.nsensor == 0 and m.nsensor == 2  # added in the spec, not in the file
    seen = 0
    for _ in range(40):
        sim.run(0.02, log_every=0, stop_on_fall=False)
        mujoco.mj_forward(m, d)  # sensors and contacts of this state
        for foot, adr in zip(sim.desc.feet, sim.bot.touch_adr):
            want = contact_normal_force(m, d, foot)
            assert d.sensordata[adr] == pytest.approx(want, rel=1e-9, abs=1e-9)
            seen += want > 1.0
    assert seen > 10  # the feet were on the ground for much of it


@needs_gymnasium
@pytest.mark.parametrize("sets", [(), ("heel_strike.alternate=true",)])
def test_torque_motors_the_c_kernel_and_the_python_loop_are_bit_identical(weights, sets):
    from bipedcli.sim.loop import KERNEL, WalkSimulation

    if KERNEL is None:
        pytest.skip("the C kernel is not built")
    logs = []
    for step in ("python", "c"):
        sim = WalkSimulation(walker(*sets), weights, seed=2, step=step)
        sim.run(5.0, log_every=1, stop_on_fall=False)  # the CPG starts at 3.43 s (a 3 s settle)
        logs.append((sim.log_array(), [s.time_s for s in sim.strikes], sim.d.qpos.copy()))
    (a, sa, qa), (b, sb, qb) = logs
    assert sim.cpg_on and len(sa) >= 2
    assert np.array_equal(a, b, equal_nan=True) and sa == sb and np.array_equal(qa, qb)
    cols = sim.columns
    tau = a[:, [cols.index(f"tau_{lab}") for lab in sim.desc.labels]]
    assert np.nanmax(np.abs(tau)) <= 100.0 + 1e-9  # the motors' ctrlrange x gear honoured
    assert np.all(np.abs(sim.d.ctrl) <= 1.0)


@needs_gymnasium
def test_the_log_is_in_the_papers_convention(weights):
    from bipedcli.sim.loop import WalkSimulation

    sim = WalkSimulation(walker(), weights, seed=0)
    sim.run(0.3, log_every=0)
    knee, hip = (sim.m.jnt_qposadr[sim.m.joint(n).id] for n in sim.desc.joint_names[1::-1])
    before = sim.d.qpos.copy()
    sim.run(sim.dt, log_every=1)  # one row: the state before this step
    cols, row = sim.columns, sim.log_array()[-1]
    assert row[cols.index("q_L_KNEE")] == -before[knee] and row[cols.index("q_L_HIP")] == before[hip]
    assert before[knee] < -0.01  # Walker2d's knee flexes negative: the log's knee flexion is positive


@needs_gymnasium
def test_a_trajectory_beyond_a_joint_limit_is_a_warning_naming_the_joint(weights):
    from bipedcli.sim.loop import WalkSimulation

    sim = WalkSimulation(walker("cpg.hip_offset_rad=0.4"), weights, seed=0)
    hips = [w for w in sim.limit_warnings if "learned trajectory" in w and "thigh" in w]
    assert hips and "above its +0.000 rad limit" in hips[0] and "deg" in hips[0]
    assert not [w for w in WalkSimulation(walker(), weights, seed=0).limit_warnings if "learned" in w and "thigh" in w]


@needs_gymnasium
def test_first_step_ankle_gains_hold_the_stance_that_the_gaits_compliant_ankle_lets_fall(weights):
    """first_step.kp_ankle / kd_ankle (walker2d.yaml: 1000 / 40 through the settle; the controller's gains unchanged):
    the robot stands on its front foot, the centre of mass over the sole. The gait's kp 30 ankle lets it tip and
    fall; the stiff one holds it, and seeds 0 and 3 (its front hip +0.04 rad) come to rest in the same state."""
    from bipedcli.sim.loop import WalkSimulation

    stand = ("first_step.settle_s=5",)
    soft = WalkSimulation(walker(*stand, "first_step.kp_ankle=null", "first_step.kd_ankle=null"), weights, seed=0)
    stiff = [WalkSimulation(walker(*stand), weights, seed=seed) for seed in (0, 3)]
    assert soft._script_gains is None and stiff[0].ctrl.kp == soft.ctrl.kp
    ankles = [i for i, k in enumerate(soft.desc.kinds) if k == "ankle"]
    assert [stiff[0]._script_gains[0][i] for i in ankles] == [1000.0, 1000.0]
    assert [g for i, g in enumerate(stiff[0]._script_gains[0]) if i not in ankles] == [
        g for i, g in enumerate(soft.ctrl.kp) if i not in ankles]
    start = [list(s.d.qpos) for s in stiff]
    assert max(abs(x - y) for x, y in zip(*start)) > 0.03  # the seeds' initial postures differ
    for sim in (soft, *stiff):
        sim.run(3.0, log_every=0)
    assert soft.fell and not any(s.fell for s in stiff)
    assert abs(stiff[0].physics.torso_pitch - stiff[1].physics.torso_pitch) < 0.01
    assert all(abs(s.physics.torso_vx) < 0.05 for s in stiff)


@needs_gymnasium
def test_first_step_ankle_gains_until_shift_hand_the_ankles_to_the_gaits_gains_when_the_shift_begins(weights):
    """first_step.ankle_gains_until: "shift" (walker2d.yaml) the stiff ankles through the settle only, "hand_over"
    until the CPG starts: the same motion through the settle, another one after it."""
    from bipedcli.sim.loop import WalkSimulation

    sims = [WalkSimulation(walker(f"first_step.ankle_gains_until={u}"), weights, seed=3, step="python")
            for u in ("shift", "hand_over")]
    settle = sims[0].cfg.first_step.settle_s
    assert sims[0]._script_gains_end == settle and sims[1]._script_gains_end == math.inf
    for sim in sims:
        sim.run(settle - 0.01, log_every=0)
    assert np.array_equal(sims[0].d.qpos, sims[1].d.qpos)
    for sim in sims:
        sim.run(0.1, log_every=0)
    assert np.abs(sims[0].d.qpos - sims[1].d.qpos).max() > 1e-3


# --------------------------------------------------------------------------- it walks
@needs_gymnasium
def test_walker2d_walks_a_few_seconds_forward(weights):
    """Seed 2 (every seed 1-10 for 60 s: the slow test below)."""
    from bipedcli.sim.loop import WalkSimulation

    sim = WalkSimulation(walker(), weights, seed=2)
    sim.run(10.0, log_every=0)  # a 3 s settle, then the CPG
    assert not sim.fell, sim.fall_reason
    assert len(sim.strikes) >= 6 and sim.forward_speed() > 0.1


@pytest.mark.slow
@needs_gymnasium
@pytest.mark.parametrize("seed", range(1, 11))
def test_walker2d_walks_60_s_from_seeds_1_to_10(weights, seed):
    from bipedcli.sim.loop import WalkSimulation

    sim = WalkSimulation(walker(), weights, seed=seed)
    sim.run(60.0, log_every=0)
    assert not sim.fell, f"seed {seed}: {sim.fall_reason} at {sim.fall_time} s"
    assert sim.forward_speed() > 0.1


@pytest.fixture(scope="module")
def mot_weights():
    """The OpenSim subject01 IK file of ../shared/data (skipped where it is absent), learned with walker2d.yaml's
    cpg/learn sections as `biped learn` would (the recording's own period and kinematic heel strikes)."""
    from conftest import shared

    from bipedcli.inputs.demonstration import load_demonstration
    from bipedcli.inputs.learn import learn

    cfg = walker()
    return learn(cfg, load_demonstration(shared("opensim-subject01/subject01_walk1_ik.mot"), cfg.demo)).weights


@pytest.mark.slow
@needs_gymnasium
@pytest.mark.parametrize("seed", range(1, 11))
def test_walker2d_walks_60_s_from_seeds_1_to_10_learned_from_the_opensim_mot(mot_weights, seed):
    """The same walker2d.yaml as the bundled demo's: its hip swings 1.6x and its ankle 0.56x the bundled demo's, the
    cpg.<kind>_range_rad normalisation gives both the same ranges (without it these weights fall at 4.0 s)."""
    from bipedcli.sim.loop import WalkSimulation

    sim = WalkSimulation(walker(), mot_weights, seed=seed)
    sim.run(60.0, log_every=0)
    assert not sim.fell, f"seed {seed}: {sim.fall_reason} at {sim.fall_time} s"
    assert sim.forward_speed() > 0.1 and len(sim.strikes) > 60


@needs_gymnasium
def test_walker2d_the_two_recordings_walk_on_the_same_normalised_ranges(weights, mot_weights):
    """walker2d.yaml's cpg.<kind>_range_rad: the two recordings' learned cycles, of different swings, have the same
    peak-to-peak on the robot (r0 times the range); with the recordings' own ranges (null) they differ by 1.6x at the
    hip, and the .mot's weights fall within a second of the hand-over."""
    from bipedcli.core.controller import CPGController
    from bipedcli.sim.loop import WalkSimulation

    cfg = walker()
    bot = Biped(build_model(cfg.robot))
    grid = np.linspace(0, 2 * np.pi, 721)

    def spans(c, w):
        ctrl = CPGController(c, w, bot.torque_limit, 0.002, layout=bot.desc)
        y = np.array([ctrl.desired_at(phi) for phi in grid])
        return {k: np.ptp(y[:, bot.desc.kinds.index(k)]) for k in ("hip", "knee", "ankle")}

    a, b = spans(cfg, weights), spans(cfg, mot_weights)
    for k in ("hip", "knee", "ankle"):
        assert abs(a[k] - b[k]) < 0.01 and abs(a[k] - cfg.cpg.amplitude_r0 * getattr(cfg.cpg, f"{k}_range_rad")) < 0.01
    own = walker("cpg.hip_range_rad=null", "cpg.knee_range_rad=null", "cpg.ankle_range_rad=null")
    a, b = spans(own, weights), spans(own, mot_weights)
    assert b["hip"] / a["hip"] > 1.5
    sim = WalkSimulation(own, mot_weights, seed=1)
    sim.run(6.0, log_every=0)
    assert sim.fell


# --------------------------------------------------------------------------- other outside models
@needs_gymnasium
def test_a_one_legged_model_stops_with_one_line_naming_what_it_lacks():
    with pytest.raises(BipedError) as exc:
        build_model(load_config(None, ["robot.model=gymnasium:envs/mujoco/assets/hopper.xml", "robot.root=free",
                                       "robot.legs='L: hip=thigh_joint knee=leg_joint ankle=foot_joint foot=foot_geom'"]).robot)
    assert "1 leg(s) given, the controller needs 2" in str(exc.value) and "\n" not in str(exc.value)


def test_a_model_with_servo_actuators_and_signs_is_refused_in_one_line():
    with pytest.raises(BipedError, match="signs and zeros need torque motors"):
        Biped(build_model(load_config(None, ["robot.signs={knee: -1}"]).robot))


@pytest.mark.skipif(model_source.package_dir("dm_control") is None, reason="dm_control not installed")
def test_dm_controls_walker_runs_through_the_cli_and_ends_in_one_line(tmp_path):
    from typer.testing import CliRunner

    from bipedcli.cli.app import app

    res = CliRunner().invoke(app, ["walk", "--config", "dm_walker.yaml", "--duration", "3", "--out", str(tmp_path / "w")])
    assert res.exit_code == 0, res.output
    assert ("FELL" in res.output and "at t =" in res.output) or "walked" in res.output.lower()
    assert "Traceback" not in res.output



@pytest.mark.skipif(model_source.package_dir("dm_control") is None, reason="dm_control not installed")
def test_dm_controls_walker_stands_still_on_its_front_foot_then_walks():
    """configs/dm_walker.yaml's statically stable first step: through the settle the robot stands still on the left
    foot alone (flat, its centre of mass over the sole), then the CPG takes over at the right heel strike and walks."""
    from bipedcli.runs.stages import weights_and_inputs
    from bipedcli.sim.loop import WalkSimulation
    from bipedcli.sim.task import Walk, run_task

    cfg = load_config("dm_walker.yaml", ["seed=3"])
    sim = WalkSimulation(cfg, weights_and_inputs(None, cfg)[0])
    run_task(sim, Walk(cfg.first_step.settle_s, log_every=1000, progress=None))
    m, d = sim.m, sim.d
    weight = float(m.body_subtreemass[sim.bot.torso_body]) * 9.81
    assert not sim.fell and not sim.strikes and not sim.cpg_on
    assert sim.physics.foot_force(0) > 0.9 * weight and sim.physics.foot_force(1) == 0.0  # the left foot alone
    assert abs(sim.physics.torso_vx) < 0.05 and abs(float(d.qvel[sim.bot.qvel_pitch])) < 0.05  # at rest
    g = m.geom(sim.desc.feet[0]).id  # the left sole: the capsule's segment, its ends along x
    ends = sorted(float(d.geom_xpos[g][0] + e * d.geom_xmat[g].reshape(3, 3)[0, 2] * m.geom_size[g][1]) for e in (-1, 1))
    assert ends[0] < float(d.subtree_com[sim.bot.torso_body][0]) < ends[1]
    run_task(sim, Walk(17.0, log_every=1000, progress=None))
    assert not sim.fell and len(sim.strikes) >= 15
    assert sim.strikes[0].leg == "R" and all(a.leg != b.leg for a, b in zip(sim.strikes, sim.strikes[1:]))


# --------------------------------------------------------------------------- the adversarial pass (issue 27)
def _cli(args, tmp_path, capsys):
    """``biped`` as the console script runs it (main: usage errors and warnings on stderr): (exit code, stderr)."""
    from bipedcli.cli.app import main

    code = main(args + ["--out", str(tmp_path / "out")])
    return code, capsys.readouterr().err


@needs_gymnasium
@pytest.mark.parametrize("model", ["humanoid.xml", "ant.xml"])
def test_a_3d_model_names_its_free_root_in_one_line(model):
    """Gymnasium's humanoid and ant, given the robot section a user would guess: their root is a free joint."""
    cfg = load_config(None, [f"robot.model=gymnasium:envs/mujoco/assets/{model}", "robot.root=free",
                             "robot.legs='L: hip=hip_1 knee=ankle_1 foot=left_ankle_geom; R: hip=hip_2 knee=ankle_2 "
                             "foot=right_ankle_geom'" if model == "ant.xml" else
                             "robot.legs='L: hip=left_hip_y knee=left_knee foot=left_foot; R: hip=right_hip_y "
                             "knee=right_knee foot=right_foot'"])
    with pytest.raises(BipedError) as exc:
        build_model(cfg.robot)
    msg = str(exc.value)
    assert "no joint 'rootx'" in msg and "free joint 'root', not planar" in msg and "\n" not in msg


@pytest.mark.parametrize("text", ["not xml at all\n", "<mujoco><worldbody>\n"])
def test_a_model_file_that_is_not_xml_is_one_line_with_the_parsers_whole_message(tmp_path, text):
    bad = tmp_path / "bad.xml"
    bad.write_text(text)
    with pytest.raises(BipedError) as exc:
        build_model(load_config(None, [f"robot.model={bad}"]).robot)
    msg = str(exc.value)
    assert "cannot be read: XML parse error" in msg and "Line number=1" in msg and "\n" not in msg


def test_a_model_without_joints_says_what_it_lacks_not_numpys_words(tmp_path):
    empty = tmp_path / "empty.xml"
    empty.write_text('<mujoco><worldbody><body><geom size="0.1"/></body></worldbody></mujoco>\n')
    with pytest.raises(BipedError) as exc:
        build_model(load_config(None, [f"robot.model={empty}"]).robot)
    msg = str(exc.value)
    assert "no joint 'rootx'" in msg and "no slide joints" in msg and "reshape" not in msg


@needs_gymnasium
def test_a_robot_standing_below_the_fall_height_is_one_line_naming_the_value(weights):
    """Gymnasium's half cheetah given walker2d's section (its torso stands at about 0.6 m, fall_height_m 0.7): not a
    'fall' at t = 0 but the value out of range; with the fall height below it, it runs."""
    from bipedcli.sim.loop import WalkSimulation

    sets = ["robot.model=gymnasium:envs/mujoco/assets/half_cheetah.xml",
            "robot.legs='L: hip=fthigh knee=fshin ankle=ffoot foot=ffoot; R: hip=bthigh knee=bshin ankle=bfoot foot=bfoot'"]
    with pytest.raises(BipedError) as exc:
        WalkSimulation(walker(*sets), weights, seed=0)
    msg = str(exc.value)
    assert "below sim.fall_height_m 0.7" in msg and "\n" not in msg
    assert 0.5 < float(msg.split("torso at ")[1].split(" m")[0]) < 0.7
    sim = WalkSimulation(walker(*sets, "sim.fall_height_m=0.3"), weights, seed=0)
    sim.run(0.05, log_every=0)
    assert not sim.fell


@needs_gymnasium
def test_a_python_warning_of_the_model_is_one_line_once_on_the_command(tmp_path, capsys):
    """The half cheetah's settotalmass: MuJoCo's compiler warns (a Python DeprecationWarning-like UserWarning) at
    each of its three compiles; the command says it once, on one line, then the out-of-range line, exit 2."""
    code, err = _cli(["walk", "--config", "walker2d.yaml", "--duration", "1",
                      "--set", "robot.model=gymnasium:envs/mujoco/assets/half_cheetah.xml",
                      "--set", "robot.legs=L: hip=fthigh knee=fshin ankle=ffoot foot=ffoot; R: hip=bthigh knee=bshin "
                      "ankle=bfoot foot=bfoot"], tmp_path, capsys)
    lines = err.strip().splitlines()
    assert code == 2 and "Traceback" not in err
    assert [ln for ln in lines if "settotalmass" in ln] == [next(ln for ln in lines if "settotalmass" in ln)]
    assert all(ln.startswith(("warning  ", "error: ")) for ln in lines), lines
    assert lines[-1].startswith("error: ") and "fall_height_m" in lines[-1]
