"""Stopping (sim.stop_at_s, `biped walk --stop-at S`): the CPG brings the robot to rest standing."""

import json

import numpy as np
import pytest
from conftest import bundled_weights
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.settings.config import load_config
from bipedcli.sim.loop import LOG_COLUMNS, WalkSimulation, walk_duration
from bipedcli.sim.stop import REST_SPEED_M_S, torso_speed

runner = CliRunner()


@pytest.fixture(scope="module")
def weights():
    cfg = load_config(SPRING)
    return bundled_weights(cfg)


# the spring-boom variant (configs/spring_boom.yaml): stopping (eq 2 with r0 = 0, the offsets moved to a double
# support) came to rest there with either posture; on the free-boom defaults only the last step does
# (sim.stop_posture: the former strike_ahead tips over the front foot)
SPRING = "spring_boom.yaml"


@pytest.fixture(scope="module")
def default_weights():
    return bundled_weights(load_config())


def _stop(weights, seed, stop_at=20.0, config=SPRING, sets=()):
    cfg = load_config(config, [f"seed={seed}", f"sim.stop_at_s={stop_at}", *sets])
    sim = WalkSimulation(cfg, weights)
    sim.run(walk_duration(cfg), log_every=cfg.sim.log_every)
    return sim


def _at_rest_in_double_support(sim) -> tuple[float, float]:
    """(the torso's largest speed, the smaller foot's smallest load) over the last 2 s of the walk."""
    log = sim.log_array()
    last = log[:, 0] >= log[-1, 0] - 2.0
    touch = log[last][:, [sim.columns.index("touch_L"), sim.columns.index("touch_R")]]
    return float(torso_speed(log, sim.columns)[last].max()), float(touch.min())


def test_last_step_posture_puts_the_swing_leg_ahead(default_weights):
    """sim.stop_posture: last_step ends with the leg that did not strike ahead (hip flexed by the split, knee
    straighter by the knee split), the struck one behind; strike_ahead (the former stop) the reverse, knees at
    their offset."""
    from bipedcli.sim.stop import stand_posture

    cfg = load_config(None, ["sim.stop_hip_split_rad=0.3", "sim.stop_knee_split_rad=0.1"])
    ctrl = WalkSimulation(cfg, default_weights).ctrl
    at = {(ctrl.leg_of[i], k): i for i, k in enumerate(ctrl.kinds)}
    ym = ctrl.y_m
    for struck in (0, 1):
        swing = 1 - struck
        new = stand_posture(ctrl, cfg.sim, struck)
        assert new[at[swing, "hip"]] == pytest.approx(ym[at[swing, "hip"]] + 0.3)
        assert new[at[struck, "hip"]] == pytest.approx(ym[at[struck, "hip"]] - 0.3)
        assert new[at[swing, "knee"]] == pytest.approx(ym[at[swing, "knee"]] - 0.1)
        assert new[at[struck, "knee"]] == pytest.approx(ym[at[struck, "knee"]] + 0.1)
        cfg.sim.stop_posture = "strike_ahead"
        old = stand_posture(ctrl, cfg.sim, struck)
        cfg.sim.stop_posture = "last_step"
        assert old[at[struck, "hip"]] == pytest.approx(ym[at[struck, "hip"]] + 0.25)
        assert old[at[swing, "hip"]] == pytest.approx(ym[at[swing, "hip"]] - 0.25)
        assert old[at[struck, "knee"]] == ym[at[struck, "knee"]] and old[at[swing, "knee"]] == ym[at[swing, "knee"]]


def test_stance_after_the_last_step_narrows_the_hips_continuously(default_weights):
    """From the last step's heel strike the offsets go to the stance (hips +-sim.stop_stance_split_rad, the landed
    leg ahead) without a jump: y_m(r) = stand + r ym_per_r is the same just before and after, the stance at r = 0."""
    from bipedcli.sim.stop import stance_posture, stand_posture

    cfg = load_config()
    ctrl = WalkSimulation(cfg, default_weights).ctrl
    ctrl.start(0.0)
    ctrl.begin_stop(stand_posture(ctrl, cfg.sim, 0))
    for _ in range(200):
        ctrl.step()
    offsets = lambda: [ctrl.stand[i] + ctrl.r * ctrl.ym_per_r[i] for i in range(ctrl.nj)]  # noqa: E731
    before, stance = offsets(), stance_posture(ctrl, cfg.sim, 1)
    assert 0 < ctrl.r < cfg.cpg.amplitude_r0 and stance != stand_posture(ctrl, cfg.sim, 0)
    ctrl.retarget_stop(stance)
    assert offsets() == pytest.approx(before, abs=1e-12)
    hips = [i for i, k in enumerate(ctrl.kinds) if k == "hip"]
    assert sorted(stance[i] - ctrl.y_m[i] for i in hips) == pytest.approx([-0.25, 0.25])
    ctrl.r = 0.0
    assert offsets() == stance
    cfg.sim.stop_stance_split_rad = None
    assert stance_posture(ctrl, cfg.sim, 1) is None
    cfg.sim.stop_stance_split_rad, cfg.sim.stop_posture = 0.25, "strike_ahead"
    assert stance_posture(ctrl, cfg.sim, 1) is None


def test_defaults_stop_with_the_swing_leg_ahead(default_weights):
    """The free-boom defaults, a stop at 5 s (seed 1): at rest in double support at the end, the leg that swung
    at the stop's heel strike in front (its foot ahead of the struck one's), the CPG's amplitude gone."""
    sim = _stop(default_weights, 1, stop_at=5.0, config=None)
    s = sim.stop_summary()
    assert not sim.fell and s["stopped"], (sim.fall_reason, s)
    speed, load = _at_rest_in_double_support(sim)
    assert speed < REST_SPEED_M_S and load > 2.0, (speed, load)
    struck = 0 if s["stop_strike_leg"] == "L" else 1
    assert sim.physics.foot_x(1 - struck) > sim.physics.foot_x(struck) + 0.05
    landed = sim.stop.landed  # the last step: the other leg's next heel strike, within a step or two
    assert landed is not None and landed.leg != s["stop_strike_leg"] and 0 < landed.time_s - s["stop_strike_s"] < 1.0
    assert s["stop_strike_s"] >= 5.0 and sim.ctrl.r < 1e-6 and 0 < s["stopping_distance_m"] < 0.4


@pytest.mark.slow
@pytest.mark.parametrize("stop_at", [15.0, 20.0, 33.3])
def test_defaults_ten_seeds_come_to_rest_standing(default_weights, stop_at):
    """Issue 26's acceptance on the free-boom defaults: --stop-at 20 (and 15, 33.3 s: not one point), seeds 1..10,
    each at rest in double support, not fallen."""
    for seed in range(1, 11):
        sim = _stop(default_weights, seed, stop_at=stop_at, config=None)
        s = sim.stop_summary()
        speed, load = _at_rest_in_double_support(sim)
        assert not sim.fell and s["stopped"], (seed, sim.fall_reason, s)
        assert speed < REST_SPEED_M_S and load > 2.0, (seed, speed, load)
        assert 0 < s["stopping_time_s"] < 4.0 and 0 < s["stopping_distance_m"] < 0.4, (seed, s)


@pytest.mark.slow
def test_defaults_rest_lasts_the_robustness_walk(default_weights):
    """The robustness set's stop (a stop at 20 s in a 60 s walk): still at rest in double support at 60 s, the
    torso above 0.3 m. Without the stance's narrower hips (stop_stance_split_rad null) the feet creep apart on
    the soft contacts and the robot sinks below the fall height before 60 s."""
    for sets, rests in (([], True), (["sim.stop_stance_split_rad=null"], False)):
        cfg = load_config(None, ["seed=1", "sim.stop_at_s=20", "sim.duration_s=60", *sets])
        sim = WalkSimulation(cfg, default_weights)
        sim.run(60.0, log_every=cfg.sim.log_every)
        if rests:
            speed, load = _at_rest_in_double_support(sim)
            assert not sim.fell and sim.stop_summary()["stopped"] and speed < REST_SPEED_M_S and load > 2.0
            assert sim.physics.torso_z > 0.3
        else:
            assert sim.fell and sim.fall_reason == "torso too low" and sim.fall_time > 40.0, (sim.fall_time, sim.fall_reason)


@pytest.mark.slow
def test_the_former_stop_tips_over_on_the_defaults(default_weights):
    """Why the default posture changed: strike_ahead (the former stop) on the free-boom defaults falls, seeds
    1..3, within 2 s of the stop's heel strike (the robot passes over its front foot)."""
    for seed in (1, 2, 3):
        sim = _stop(default_weights, seed, config=None, sets=["sim.stop_posture=strike_ahead"])
        strike = sim.stop_strike
        assert strike is not None and sim.fell and sim.fall_time < strike.time_s + 2.0, (seed, sim.fall_time)


@pytest.mark.slow
def test_ten_seeds_come_to_rest_standing(weights):
    """The spring boom, --stop-at 20, seeds 1..10: at rest (torso speed < 0.02 m/s over the last 2 s), not fallen, both feet
    loaded (double support). A seed that falls before 20 s falls on flat ground without a stop as well (its
    first step, not the stop); it is counted apart."""
    rested, early = [], []
    for seed in range(1, 11):
        sim = _stop(weights, seed)
        s = sim.stop_summary()
        if sim.fell and sim.fall_time < 20.0:
            early.append(seed)
            continue
        log = sim.log_array()
        last = log[:, 0] >= log[-1, 0] - 2.0
        assert not sim.fell, (seed, sim.fall_reason)
        assert torso_speed(log)[last].max() < REST_SPEED_M_S, seed
        touch = log[last][:, [LOG_COLUMNS.index("touch_L"), LOG_COLUMNS.index("touch_R")]]
        assert touch.min() > 2.0, (seed, touch.min())  # double support: both feet carry weight to the end
        assert s["stopped"] and 0 < s["stopping_time_s"] < 4.0 and 0 <= s["stopping_distance_m"] < 0.5, (seed, s)  # the last step and the settling: within 2 walking steps
        assert s["stop_strike_s"] >= 20.0 and sim.ctrl.r < 1e-6
        rested.append(seed)
    assert len(rested) + len(early) == 10 and len(rested) >= 9, (rested, early)


def test_stop_in_c_equals_python(weights, monkeypatch):
    """The stop (r0 -> 0, offsets following r) is bit-identical in the C kernel and the Python loop."""
    import bipedcli.sim.loop as simulation

    if simulation.KERNEL is None:
        pytest.skip("the C kernel was not built on this machine (pure-Python loop in use)")
    cfg = load_config(SPRING, ["sim.stop_at_s=6.5", "seed=4"])
    runs = []
    for step in ("c", "python"):
        sim = WalkSimulation(cfg, weights, step=step)
        sim.run(4.0, log_every=3)
        sim.run(5.0, log_every=3)  # the stop falls inside this call
        runs.append(sim)
    a, b = runs
    assert a.ctrl.stopping and a.stop_strike is not None
    assert np.array_equal(a.log_array(), b.log_array(), equal_nan=True)
    assert a.ctrl.get_state() == b.ctrl.get_state() and np.array_equal(a.d.qpos, b.d.qpos)


def test_no_stop_by_default(weights):
    sim = WalkSimulation(load_config(SPRING), weights)
    sim.run(3.0)
    assert sim.stop_summary() == {} and not sim.ctrl.stopping


@pytest.mark.slow
def test_walk_stop_at_cli(tmp_path):
    """--stop-at without --duration walks until 6 s past the stop; summary.json says how it stopped."""
    out = tmp_path / "stop"
    res = runner.invoke(app, ["walk", "--config", SPRING, "--stop-at", "5", "--set", "sim.duration_s=4", "--out", str(out)])
    assert res.exit_code == 0, res.output
    s = json.loads((out / "summary.json").read_text())
    assert s["sim_time_s"] == pytest.approx(11.0, abs=0.01) and s["stop_at_s"] == 5.0
    assert s["stopped"] is True and not s["fell"]
    assert s["stopping_time_s"] > 0 and s["stopping_distance_m"] >= 0
    res = runner.invoke(app, ["walk", "--stop-at", "-1", "--out", str(tmp_path / "bad")])
    assert res.exit_code == 2 and "sim.stop_at_s" in res.output


def test_the_filmstrip_of_a_stopped_walk_shows_the_stop():
    import pandas as pd

    from bipedcli.experiments.walk import STOP_FILM_S, filmstrip_window

    ts = pd.DataFrame({"time_s": np.arange(0, 30, 0.005)})
    steps = pd.DataFrame({"time_s": [1.0, 1.4, 1.8, 20.3]})
    assert filmstrip_window(steps, ts, {"stopped": True, "stop_strike_s": 20.3}) == (20.3, 20.3 + STOP_FILM_S, 5.0)
    assert filmstrip_window(steps, ts, {"stopped": False}) == (1.8, 20.3, 15.0)
