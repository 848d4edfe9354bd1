"""`biped walk`: the closed loop in MuJoCo, end to end and against the paper's entrainment claims."""

import json

import numpy as np
import pandas as pd
import pytest
from conftest import BUNDLED_DEMO
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.core.controller import CPGController
from bipedcli.experiments.walk import run_walk
from bipedcli.inputs.demonstration import load_demonstration
from bipedcli.inputs.learn import learn
from bipedcli.settings.config import load_config
from bipedcli.sim.loop import LOG_COLUMNS, WalkSimulation

runner = CliRunner()


@pytest.fixture(scope="module")
def weights():
    cfg = load_config()
    return learn(cfg, load_demonstration(BUNDLED_DEMO, cfg.demo)).weights


def _walk(weights, duration, *sets, config=None):
    cfg = load_config(config, list(sets))
    return run_walk(cfg, weights, duration=duration).summary


@pytest.mark.slow
def test_walks_60_s_from_standing(weights):
    s = _walk(weights, 60.0)
    assert not s["fell"] and s["fall_time_s"] is None
    assert s["n_steps"] >= 100
    assert s["mean_speed_m_s"] >= 0.2
    assert s["step_period_cv"] <= 0.02
    assert s["cpg_start_s"] is not None and s["cpg_start_s"] < 2.0


@pytest.mark.slow
@pytest.mark.parametrize("gain,duration", [(0.2, 150.0), (0.8, 60.0)])
def test_frequency_entrains_to_the_stepping_rhythm(weights, gain, duration):
    """From omega0 = 4.83 rad/s, omega converges and pi/omega matches the stepping period (Section 4.2).

    The robot's stepping follows the CPG, so omega creeps up at a fraction of K per step:
    K = 0.2 needs about 250 steps (150 s), K = 0.8 about 60. On the spring-boom variant (the former defaults):
    on the free-boom defaults K = 0.2 falls at 3 s and K = 0.8 needs 150 s (issue 17's note).
    """
    s = _walk(weights, duration, f"cpg.adaptation_gain={gain}", config="spring_boom.yaml")
    assert not s["fell"]
    assert abs(s["pi_over_omega_s"] - s["step_period_s"]) / s["step_period_s"] <= 0.02
    assert s["omega_final_rad_s"] > 6.0  # it moved far from 4.83
    assert abs(s["omega_change_last_steps"]) < 0.005  # converged


@pytest.mark.slow
def test_perturbed_initial_postures_still_walk(weights):
    """The gait is an attractor: at least 8 of 10 perturbed starts walk on (20 s each)."""
    ok = 0
    for seed in range(1, 11):
        s = _walk(weights, 20.0, f"seed={seed}")
        ok += (not s["fell"]) and s["mean_speed_m_s"] > 0.2
    assert ok >= 8


@pytest.mark.slow
def test_snapshot_forks_bit_for_bit(weights):
    cfg = load_config()
    sim = WalkSimulation(cfg, weights)
    sim.run(5.0)
    snap = sim.snapshot()
    sim.run(1.5)
    first = (sim.d.qpos.copy(), sim.ctrl.get_state(), [s.time_s for s in sim.strikes])
    sim.restore(snap)
    sim.run(1.5)
    assert np.array_equal(first[0], sim.d.qpos)
    assert first[1] == sim.ctrl.get_state()
    assert first[2] == [s.time_s for s in sim.strikes]


@pytest.mark.slow
def test_phase_reset_resets_reference_phase(weights):
    """At each heel strike after the first, phi_ref jumps to phi_robot + alpha (eq 17, 20)."""
    cfg = load_config()
    sim = WalkSimulation(cfg, weights)
    sim.run(10.0)
    alpha = cfg.cpg.reset_offset_rad
    after = [s for s in sim.strikes[1:] if s.time_s > 3.0]  # once entrained (the first resets are larger)
    assert len(after) > 10
    # the logged strike rows hold phi_ref before the reset; after it the phase is phi_robot + alpha
    before = np.array([s.phi_ref_before for s in after])
    target = np.array([(0.0 if s.leg == "L" else np.pi) + alpha for s in after])
    d = np.mod(before - target + np.pi, 2 * np.pi) - np.pi
    assert np.all(np.abs(d) < 0.6)  # entrained: each reset is a small correction
    legs = [s.leg for s in sim.strikes]
    assert all(x != y for x, y in zip(legs, legs[1:]))  # strikes alternate


@pytest.mark.slow
def test_walk_cli_outputs(tmp_path):
    from rerun.chunk import RrdReader

    out = tmp_path / "walk"
    res = runner.invoke(app, ["walk", "--duration", "6", "--out", str(out)])
    assert res.exit_code == 0, res.output
    s = json.loads((out / "summary.json").read_text())
    for key in ("fell", "fall_time_s", "sim_time_s", "n_steps", "step_period_s", "step_period_cv",
                "omega_final_rad_s", "mean_speed_m_s", "wall_time_s", "sim_steps_per_s", "omega_change_last_steps"):
        assert key in s
    assert s["sim_time_s"] == pytest.approx(6.0, abs=0.01) and not s["fell"]
    assert "robot.boom.pitch" in s["assumptions"] and "provenance" in s
    ts = pd.read_parquet(out / "timeseries.parquet")
    assert list(ts.columns) == list(LOG_COLUMNS)
    assert ts["cpg_on"].any() and (ts["touch_L"] > 0).any()
    steps = pd.read_parquet(out / "steps.parquet")
    assert len(steps) == s["n_steps"] and set(steps["leg"]) == {"L", "R"}
    # the rerun stream holds the robot's geometry and the joint signals
    entities = {}
    for chunk in RrdReader(str(out / "walk.rrd")).stream().to_chunks():
        entities.setdefault(chunk.entity_path, []).extend(chunk.to_record_batch().schema.names)
    assert "Capsules3D:quaternions" in entities["/robot/links"]
    assert "Points3D:positions" in entities["/robot/joints"]
    assert "Scalars:scalars" in entities["/signals/L_HIP/angle_rad/actual"]
    assert "Scalars:scalars" in entities["/cpg/omega_ref_rad_s"]
    assert any(p.startswith("/events/heel_strike") for p in entities)
    # the filmstrip shows something (not a blank image)
    import matplotlib.image as mpimg

    img = mpimg.imread(out / "filmstrip.png")
    assert img.shape[1] > 3 * img.shape[0] and img[..., :3].std() > 0.05


@pytest.mark.slow
def test_a_fall_after_a_few_steps_is_reported(tmp_path):
    """Without the boom's mass (robot.boom.mass_x_kg = 0) the free-pitch robot falls after its first steps (at
    about 2 s, a few steps): a short step list, a cv only from two step periods on; still a clean report."""
    out = tmp_path / "fall3"
    res = runner.invoke(app, ["walk", "--duration", "6", "--set", "robot.boom.mass_x_kg=0", "--out", str(out)])
    assert res.exit_code == 0, res.output
    s = json.loads((out / "summary.json").read_text())
    assert s["fell"] is True, "no boom mass is expected to fall; pick another setting if the gait changed"
    assert "FELL" in res.output
    periods = pd.read_parquet(out / "steps.parquet")["step_period_s"].dropna()
    assert 1 <= s["n_steps"] <= 6 and (s["step_period_cv"] is None) == (len(periods) < 2)
    assert s["fall_reason"] in ("torso too low", "torso pitched over") and 1.0 < s["fall_time_s"] < 6.0
    assert s["sim_time_s"] == pytest.approx(s["fall_time_s"])  # the walk stopped at the fall
    assert (out / "filmstrip.png").is_file() and (out / "walk.rrd").is_file()


@pytest.mark.slow
def test_a_fall_is_reported_not_a_crash(tmp_path):
    out = tmp_path / "fall"
    res = runner.invoke(app, ["walk", "--duration", "5", "--set", "pd.kp_knee=1", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "FELL" in res.output
    s = json.loads((out / "summary.json").read_text())
    assert s["fell"] is True and s["fall_time_s"] < 5.0


@pytest.mark.parametrize("args,message", [
    (["--weights", "nope.json"], "weight file not found"),
    (["--set", "cpg.amplitude_r0=-1"], "cpg.amplitude_r0"),
    (["--set", "robot.boom_pitch_stifness=3"], "unknown config key"),
    (["--duration", "-2"], "sim.duration_s"),
])
def test_walk_bad_input(tmp_path, args, message):
    out = tmp_path / "o"
    res = runner.invoke(app, ["walk", *args, "--out", str(out)])
    assert res.exit_code == 2 and message in res.output and "Traceback" not in res.output
    assert not out.exists()


@pytest.mark.slow
def test_c_kernel_equals_the_python_loop(weights, monkeypatch):
    """The optional C kernel of the loop (bipedcli/sim/_cpgloop.c) gives the Python loop's trajectories exactly."""
    import bipedcli.sim.loop as simulation

    if simulation.KERNEL is None:
        pytest.skip("the C kernel was not built on this machine (pure-Python loop in use)")
    cfg = load_config()
    runs = []
    for step in ("c", "python"):
        sim = WalkSimulation(cfg, weights, step=step)
        sim.run(8.0, log_every=5)
        sim.push = (sim.time + 0.2, sim.time + 0.3, 6.0)  # a push, and a stop at a phase
        sim.run(2.0, log_every=3)
        sim.run(1.0, stop_at_phase=2.0)
        runs.append(sim)
    a, b = runs
    assert len(a.strikes) > 15
    assert np.array_equal(a.log_array(), b.log_array(), equal_nan=True)
    assert np.array_equal(a.d.qpos, b.d.qpos) and a.time == b.time
    assert a.ctrl.get_state() == b.ctrl.get_state()
    assert [s.time_s for s in a.strikes] == [s.time_s for s in b.strikes]


@pytest.mark.slow
def test_filmstrip_falls_back_to_stick_figures_without_opengl(weights, monkeypatch):
    """Where no OpenGL context exists the same recorded states are drawn as stick figures."""
    import io

    import matplotlib.image as mpimg

    from bipedcli.experiments.walk import qpos_rows
    from bipedcli.graphics import filmstrip
    from bipedcli.robot.model import skeleton

    def no_gl(*a, **k):
        raise RuntimeError("no OpenGL here")

    monkeypatch.setattr(filmstrip, "_render", no_gl)
    res = run_walk(load_config(), weights, duration=3.0)
    q = qpos_rows(res.timeseries, res.sim.z0)[-6:]
    png, how = filmstrip.filmstrip_png(res.sim.m, np.arange(6) / 15, q, skeleton(res.sim.m, q), "test")
    assert how == "stick figure"
    img = mpimg.imread(io.BytesIO(png))
    assert img.shape[1] > 3 * img.shape[0] and img[..., :3].std() > 0.05


@pytest.mark.slow
@pytest.mark.parametrize("name", ["mot", "csv"])
def test_walks_on_weights_from_another_recording(name, other_recordings):
    """Weights learned from a recording the defaults were not tuned on (no force plate) still walk."""
    cfg = load_config()
    w = learn(cfg, load_demonstration(other_recordings[name], cfg.demo)).weights
    s = run_walk(cfg, w, duration=40.0).summary
    assert not s["fell"] and s["mean_speed_m_s"] > 0.15 and s["step_period_cv"] < 0.02


@pytest.mark.slow
def test_controller_phase_update_is_eq10_with_reference_coupling(weights):
    """One CPGController.step advances the phases by dt * phase_velocity (eq 10-11 + reference coupling)."""
    from bipedcli.core.controller import CPGController
    from bipedcli.core.oscillators import phase_velocity

    cfg = load_config()
    c = CPGController(cfg, weights, np.array([1.5, 3.0, 1.5, 3.0]), dt=1e-3)
    c.start(1.0)
    c.phi = [1.3, 0.9, 4.0, 4.4]  # off the locked relations, so every coupling term acts
    c.omega_ref = 7.0
    phi0, ref0 = np.array(c.phi), c.phi_ref
    c.step()
    expected = phi0 + 1e-3 * phase_velocity(phi0, np.full(4, 7.0), cfg.cpg.coupling_gain, ref0,
                                            cfg.cpg.reference_gain)
    assert np.allclose(c.phi, expected, rtol=0, atol=1e-12)
    assert c.phi_ref == pytest.approx(ref0 + 1e-3 * c.omega_ref)


@pytest.mark.slow
def test_first_step_hands_over_to_the_cpg_without_a_jump(weights):
    """The script ends in the CPG's posture at the hand-over phase; at the first right heel strike
    the CPG starts there, so the desired angles are continuous across the hand-over."""
    from bipedcli.core.phase_reset import RIGHT, reset_phase

    cfg = load_config()
    sim = WalkSimulation(cfg, weights)
    end, end_v = sim.script.target(sim.script.end_s + 1.0)
    assert end == pytest.approx(sim.ctrl.desired_at(sim.handover_phase), abs=1e-12) and end_v == [0.0] * 4
    c = CPGController(cfg, weights, sim.bot.torque_limit, sim.dt)
    c.start(reset_phase(RIGHT, cfg.cpg.reset_offset_rad))
    assert c.y == pytest.approx(end, abs=1e-9)
    # in the closed loop: the des_* columns around the CPG's start
    sim.run(3.0, log_every=1)
    ts = sim.log_array()
    on = np.flatnonzero(ts[:, LOG_COLUMNS.index("cpg_on")] == 1.0)[0]
    des = ts[:, [LOG_COLUMNS.index(f"des_{j}") for j in ("L_HIP", "L_KNEE", "R_HIP", "R_KNEE")]]
    assert sim.t_cpg == pytest.approx(ts[on, 0])
    jump = np.abs(des[on] - des[on - 1])
    typical = np.abs(np.diff(des[on:on + 200], axis=0)).max(axis=0)
    assert np.all(jump <= np.maximum(3 * typical, 0.02)), (jump, typical)


@pytest.mark.slow
def test_actuators_apply_the_controllers_pd_torques(weights):
    """The MuJoCo actuators' joint torques equal CPGController.torques (the logged tau_*), clipped too:
    in the first step and on the CPG, with the default torque limits and with low ones."""
    cols = [LOG_COLUMNS.index(f"tau_{j}") for j in ("L_HIP", "L_KNEE", "R_HIP", "R_KNEE")]
    saturated = 0
    for limit, t0 in ((1.5, 0.0), (1.5, 4.0), (0.4, 0.0), (0.4, 1.5)):
        sim = WalkSimulation(load_config(None, [f"robot.motor_torque_limit_nm={limit}"]), weights)
        sim.run(t0)
        for _ in range(200):
            sim.run(sim.dt, log_every=1)  # the row is logged before the step that applies the torques
            tau = sim.log_array()[-1, cols]
            applied = sim.d.qfrc_actuator[sim.bot.joint_qvel]
            assert applied == pytest.approx(tau, rel=1e-9, abs=1e-9)
            saturated += int(np.any(np.isclose(np.abs(tau), sim.bot.torque_limit)))
    assert saturated > 0  # the clipping was exercised


@pytest.mark.slow
@pytest.mark.parametrize("stop_on_fall", [True, False])
def test_c_kernel_equals_the_python_loop_through_a_fall(weights, monkeypatch, stop_on_fall):
    """A hard push makes the robot fall: same fall, same rows, same end in both implementations."""
    import bipedcli.sim.loop as simulation

    if simulation.KERNEL is None:
        pytest.skip("the C kernel was not built on this machine (pure-Python loop in use)")
    cfg = load_config()
    runs = []
    ticks = []
    for step in ("c", "python"):
        sim = WalkSimulation(cfg, weights, step=step)
        sim.run(6.0)
        sim.push = (sim.time + 0.1, sim.time + 0.2, 40.0)
        seen = []
        sim.run(2.0, log_every=2, stop_on_fall=stop_on_fall, progress=seen.append)
        runs.append(sim)
        ticks.append(seen)
    a, b = runs
    assert a.fell and b.fell and a.fall_reason == b.fall_reason and a.fall_time == b.fall_time
    assert np.array_equal(a.log_array(), b.log_array(), equal_nan=True)
    assert np.array_equal(a.d.qpos, b.d.qpos) and a.time == b.time
    assert a.ctrl.get_state() == b.ctrl.get_state()
    assert ticks[0][-1] == ticks[1][-1] and len(ticks[0]) > 2
    if not stop_on_fall:
        assert a.time == pytest.approx(8.0, abs=0.01)


def test_a_stale_or_mismatched_kernel_is_refused(tmp_path, monkeypatch):
    """The .so carries the hash of its source: another source (a stale build) falls back to Python with a warning."""
    import bipedcli.sim.kernel as simulation

    if simulation.KERNEL is None:
        pytest.skip("the C kernel was not built on this machine (pure-Python loop in use)")
    src = simulation.KERNEL_SOURCE.read_bytes()
    edited = tmp_path / "_cpgloop.c"
    edited.write_bytes(src.replace(b"#define NJ_MAX 8 ", b"#define NJ_MAX 9 "))
    monkeypatch.setattr(simulation, "KERNEL_SOURCE", edited)
    with pytest.warns(RuntimeWarning, match="stale build"):
        assert simulation._load_kernel() is None
    monkeypatch.setattr(simulation, "KERNEL_SOURCE", tmp_path / "absent.c")  # an installed wheel: no source
    assert simulation._load_kernel() is not None
    monkeypatch.setattr(simulation, "_layout", lambda: "BipedParams:1;")
    with pytest.warns(RuntimeWarning, match="disagrees"):
        assert simulation._load_kernel() is None


def test_the_kernel_source_carries_its_own_hash():
    """_cpgloop.c's BIPED_SOURCE_HASH is the sha256 of the file with that string blanked (update it when editing)."""
    import re

    import bipedcli.sim.kernel as simulation

    src = simulation.KERNEL_SOURCE.read_bytes()
    written = re.search(rb'#define BIPED_SOURCE_HASH "([0-9a-f]*)"', src).group(1).decode()
    assert written == simulation.kernel_source_hash(src), (
        f'set #define BIPED_SOURCE_HASH "{simulation.kernel_source_hash(src)}" in {simulation.KERNEL_SOURCE}')


def test_pure_python_switch_and_the_kernel_in_use():
    import os
    import subprocess
    import sys

    code = "import bipedcli.sim.loop as s; print(s.KERNEL is None)"
    env = {**os.environ, "BIPEDCLI_PURE_PYTHON": "1"}
    out = subprocess.run([sys.executable, "-W", "error", "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.strip() == "True", out.stderr


def test_the_kernel_reads_and_writes_the_controllers_own_state_buffer(weights):
    """One state buffer: the C kernel points at CPGController.state and Detector.state and changes them in place;
    a snapshot is a copy of them (equal when bit-equal, picklable for the workers), a restore writes into them."""
    import ctypes
    import pickle

    import bipedcli.sim.loop as simulation

    if simulation.KERNEL is None:
        pytest.skip("the C kernel was not built on this machine (pure-Python loop in use)")
    sim = WalkSimulation(load_config(), weights, step="c")
    sim.run(3.0)
    assert sim.cpg_on and sim._kernel is not None
    cpg, det = sim.ctrl.state, sim.det.state
    assert sim._kernel.P.cpg == ctypes.addressof(cpg) and sim._kernel.P.det == ctypes.addressof(det)
    snap = sim.snapshot()
    phi_ref, last = cpg.phi_ref, det.last_time
    sim.run(1.0)
    assert sim.ctrl.state is cpg and sim.det.state is det  # the same buffers, changed by the kernel
    assert cpg.phi_ref > phi_ref + 5.0 and det.last_time > last and sim.ctrl.phi_ref == cpg.phi_ref
    assert sim.ctrl.get_state() != snap["ctrl"]
    sim.restore(pickle.loads(pickle.dumps(snap)))  # as a worker gets it
    assert sim.ctrl.state is cpg and sim.ctrl.get_state() == snap["ctrl"] and sim.det.get_state() == snap["det"]
    with pytest.raises(TypeError):
        sim.ctrl.set_state(sim.det.get_state())
