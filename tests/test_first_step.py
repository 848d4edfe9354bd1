"""The hand-designed first step (bipedcli/core/first_step.py): the script itself, its standing posture,
and that it starts walking from every perturbed initial posture (issue 9, item 12)."""

import numpy as np
import pytest
from conftest import bundled_weights

from bipedcli.core.first_step import FirstStep, double_support_rear_knee
from bipedcli.inputs.demonstration import load_demonstration
from bipedcli.inputs.learn import learn
from bipedcli.robot.model import Biped, build_model
from bipedcli.settings.config import load_config
from bipedcli.sim.loop import WalkSimulation

HANDOVER = [-0.0033, 0.3763, 0.3014, 0.2591]  # about the CPG's posture at phi_ref = pi + alpha


@pytest.fixture(scope="module")
def weights():
    cfg = load_config(SPRING)
    return bundled_weights(cfg)


# the spring-boom variant (configs/spring_boom.yaml, the former defaults, bit for bit): the first step's design (a level stance at rest, every seed starting)
# is tested there; on the free-boom defaults of issue 17 the stance is not at rest, but seeds 1..10 start and walk 60 s (below)
SPRING = "spring_boom.yaml"


def _script(*sets, handover=HANDOVER):
    return FirstStep(load_config(None, list(sets)).first_step, handover)


# --------------------------------------------------------------------------- the script
@pytest.mark.parametrize("sets", [(), ("first_step.settle_s=0", "first_step.swing_s=0.3")])
def test_script_starts_in_its_posture_and_ends_in_the_handover_posture(sets):
    fs = _script(*sets)
    cfg = load_config(None, list(sets)).first_step
    assert fs.initial == [cfg.front_hip_rad, cfg.front_knee_rad, cfg.rear_hip_rad, cfg.rear_knee_rad]
    y, v = fs.target(0.0)
    assert y == pytest.approx(fs.initial, abs=1e-15) and v == pytest.approx([0.0] * 4, abs=1e-15)
    assert fs.lift_s == pytest.approx(cfg.settle_s + cfg.shift_s)
    assert fs.end_s == pytest.approx(cfg.settle_s + cfg.shift_s + cfg.swing_s)
    # the final target is the hand-over posture it was given, exactly, and it is held at rest
    for t in (fs.end_s - 1e-9, fs.end_s, fs.end_s + 0.5, fs.end_s + 100.0):
        y, v = fs.target(t)
        assert y == pytest.approx(HANDOVER, abs=1e-12) and v == pytest.approx([0.0] * 4, abs=1e-6)
    assert fs.target(fs.end_s) == (HANDOVER, [0.0] * 4)


def test_script_is_continuous_and_its_velocities_are_the_derivative():
    fs = _script()
    dt = 1e-4
    t = np.arange(0.0, fs.end_s + 0.2, dt)
    y = np.array([fs.target(x)[0] for x in t])
    v = np.array([fs.target(x)[1] for x in t])
    vmax = np.abs(v).max()
    assert vmax < 30.0  # rad/s: a smooth blend, no step
    # continuous in time: no step larger than the largest velocity allows
    assert np.abs(np.diff(y, axis=0)).max() <= vmax * dt * 1.01
    # the velocity is the derivative of the angle (central differences) and is continuous too
    num = (y[2:] - y[:-2]) / (2 * dt)
    assert np.abs(num - v[1:-1]).max() < 1e-3 * max(vmax, 1.0)
    assert np.abs(np.diff(v, axis=0)).max() < 0.05 * vmax
    # at the knots (start of shift, mid-swing, end) the minimum-jerk blends meet at rest
    for k in fs.times:
        assert fs.target(float(k))[1] == pytest.approx([0.0] * 4, abs=1e-9)


def test_script_hands_over_to_the_cpgs_own_posture(weights):
    """In the simulation the script is built from the CPG's posture at the hand-over phase and ends there."""
    sim = WalkSimulation(load_config(SPRING), weights)
    handover = sim.ctrl.desired_at(sim.handover_phase)
    y, v = sim.script.target(sim.script.end_s)
    assert y == pytest.approx(handover, abs=1e-12) and v == [0.0] * 4


# --------------------------------------------------------------------------- the standing posture
def test_default_stance_is_double_support_at_rest():
    """Both feet on the ground, the centre of mass between them: a statically stable start."""
    cfg = load_config(SPRING)
    bot = Biped(build_model(cfg.robot, cfg.sim.timestep_s, cfg.pd))
    fs = FirstStep(cfg.first_step, HANDOVER)
    bot.set_posture(*fs.initial)
    (x_l, z_l), (x_r, z_r) = bot.foot_positions()
    assert abs(z_l - z_r) < 1e-3
    assert x_r < float(bot.data.subtree_com[bot.torso_body][0]) < x_l
    c = cfg.first_step
    knee = double_support_rear_knee(bot, c.front_hip_rad, c.front_knee_rad, c.rear_hip_rad)
    assert knee == pytest.approx(c.rear_knee_rad, abs=2e-3)


def test_default_stance_stays_at_rest_when_held(weights):
    """Held in the standing posture (a long settle), the robot does not tip: both feet keep their load."""
    sim = WalkSimulation(load_config(SPRING, ["first_step.settle_s=1.0"]), weights)
    sim.run(0.9)
    assert not sim.fell and not sim.cpg_on
    x, _, pitch = sim.bot.torso_pose
    assert abs(x) < 2e-3 and abs(pitch) < 0.02
    assert np.all(sim.bot.touch_forces() > 3.0)


# --------------------------------------------------------------------------- it starts walking from every seed
def _falls(weights, seeds, duration, *sets, config=SPRING):
    out = []
    for seed in seeds:
        sim = WalkSimulation(load_config(config, [f"seed={seed}", *sets]), weights)
        sim.run(duration)
        if sim.fell or sim.t_cpg is None or sim.forward_speed() < 0.2:
            out.append((seed, sim.fall_time, sim.fall_reason, sim.t_cpg))
    return out


@pytest.mark.slow
def test_seeds_1_to_20_at_the_default_noise_walk_30_s(weights):
    """`biped walk --seed N --duration 30`, N = 1..20, on the defaults: none falls (issue 9, item 12)."""
    assert _falls(weights, range(1, 21), 30.0) == []


@pytest.mark.slow
def test_the_free_boom_defaults_walk_60_s_from_seeds_1_to_10(weights):
    """Issue 17's acceptance: no pitch spring, eq 17 with alpha = 0, and every seed 1..10 walks 60 s."""
    cfg = load_config()
    assert cfg.robot.boom.pitch == "free" and cfg.cpg.reset_offset_rad == 0.0
    assert _falls(weights, range(1, 11), 60.0, config=None) == []


@pytest.mark.slow
def test_first_step_has_a_margin_beyond_the_default_noise(weights):
    """1.5 times the default start noise, other seeds (21..40): they walk on too (20 s each)."""
    noise = 1.5 * load_config(SPRING).sim.init_noise_rad
    assert _falls(weights, range(21, 41), 20.0, f"sim.init_noise_rad={noise}") == []


def test_unperturbed_start_hands_over_soon_after_the_script(weights):
    """Seed 0: the right heel strikes shortly after the swing (no long wait in the hand-over posture)."""
    cfg = load_config(SPRING)
    sim = WalkSimulation(cfg, weights)
    sim.run(3.0)
    assert not sim.fell and sim.t_cpg is not None
    assert sim.script.lift_s < sim.t_cpg < sim.script.end_s + 0.5 * cfg.first_step.timeout_s


@pytest.mark.slow
@pytest.mark.parametrize("name", ["mot", "csv"])
def test_first_step_starts_walking_on_weights_from_another_recording(name, other_recordings):
    """The script ends in the CPG's hand-over posture, which depends on the weights: with the
    weights of a recording the defaults were not tuned on, seeds 0..40 start walking too."""
    cfg = load_config(SPRING)
    w = learn(cfg, load_demonstration(other_recordings[name], cfg.demo)).weights
    assert _falls(w, range(0, 41), 20.0) == []


# --------------------------------------------------------------------------- first_step.mode trajectory
def _ring(phi):
    """A stand-in for the CPG's posture at phi_ref: each joint a different sinusoid."""
    return [0.3 * np.sin(phi), 0.4 + 0.2 * np.cos(phi), -0.3 * np.sin(phi), 0.4 - 0.2 * np.cos(phi)]


def test_played_first_step_holds_the_initial_posture_then_plays_the_trajectory_into_the_handover():
    cfg = load_config(None, ["first_step.mode=trajectory", "first_step.settle_s=0.2", "first_step.step_s=0.5"]).first_step
    alpha = 0.3
    initial = [0.1, 0.2, -0.1, 0.05]
    fs = FirstStep(cfg, _ring(np.pi + alpha), trajectory=_ring, alpha=alpha, initial=initial)
    assert fs.initial == initial and fs.end_s == pytest.approx(0.7) and fs.lift_s == pytest.approx(0.45)
    for t in (0.0, 0.1, 0.19):
        y, v = fs.target(t)
        assert y == pytest.approx(initial) and v == pytest.approx([0.0] * 4)
    y, _ = fs.target(0.7 + 1e-6)
    assert y == pytest.approx(_ring(np.pi + alpha))
    y, _ = fs.target(0.2 + 0.25)  # halfway in time = halfway in phase (minimum jerk is symmetric)
    assert y == pytest.approx(_ring(alpha + np.pi / 2), abs=0.02)


def test_played_first_step_on_the_robot_starts_level_and_hands_over_to_the_cpg(weights):
    cfg = load_config(None, ["first_step.mode=trajectory", "robot.boom.pitch=locked", "cpg.hip_offset_rad=0.15"])
    sim = WalkSimulation(cfg, weights)
    (_, z_front), (_, z_rear) = sim.bot.foot_positions()
    assert z_rear == pytest.approx(z_front, abs=1e-4)  # both feet on the ground: the rear knee found
    assert sim.script.keys[-1] == pytest.approx(sim.ctrl.desired_at(np.pi + cfg.cpg.reset_offset_rad))
    sim.run(5.0, log_every=20)
    assert sim.t_cpg is not None and not sim.fell
