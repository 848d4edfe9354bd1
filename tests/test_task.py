"""Tasks (sim/task.py): the driver calls the hooks in order, the loop calls on_strike at every heel strike, and
a trial run as a task is the trial written out by hand (same survival, same state, C and Python alike)."""

import math

import numpy as np
import pytest
from conftest import bundled_weights

from bipedcli.experiments import sweep
from bipedcli.experiments.stumble import StumbleTrial, begin, hold
from bipedcli.experiments.trials import PushTrial
from bipedcli.settings.config import load_config
from bipedcli.sim.loop import KERNEL, WalkSimulation
from bipedcli.sim.records import NO_PUSH, Push
from bipedcli.sim.task import Stretch, Task, Walk, run_task

STEPS = ["python"] + (["c"] if KERNEL is not None else [])


@pytest.fixture(scope="module")
def setup():
    cfg = load_config(overrides=["sweep.warmup_s=6", "sweep.warmup_tolerance=null", "sweep.judge_s=2.5",
                                 "sweep.progress_window_s=1.5"])  # the sweep's own progress window: 0.3 m in 1.5 s
    weights = bundled_weights(cfg)
    return cfg, weights, sweep.make_snapshot(cfg, weights)


class Recorder(Task):
    """Three 0.5 s stretches, each hook's call written down; ends early after ``stop_after`` strikes."""

    def __init__(self, stop_after=None):
        self.calls, self.strikes, self.left, self.stop_after = [], [], 3, stop_after

    def initialize_episode(self, sim):
        self.calls.append("init")
        self.n0 = len(sim.strikes)

    def before_step(self, sim):
        self.calls.append("before")
        if not self.left:
            return None
        self.left -= 1
        return Stretch(0.5)

    def after_step(self, sim):
        self.calls.append("after")

    def on_strike(self, sim, strike):
        assert strike is sim.strikes[-1]
        self.strikes.append(strike)

    def should_stop(self, sim):
        return self.stop_after is not None and len(self.strikes) >= self.stop_after

    def result(self, sim):
        self.calls.append("result")
        return len(sim.strikes) - self.n0


@pytest.mark.parametrize("step", STEPS)
def test_the_driver_calls_the_hooks_in_order_and_the_loop_each_strike(setup, step):
    cfg, weights, snap = setup
    sim = WalkSimulation(cfg, weights, step=step)
    sim.restore(snap)
    t0, rec = sim.time, Recorder()
    n = run_task(sim, rec)
    assert rec.calls == ["init"] + ["before", "after"] * 3 + ["before", "result"]
    assert sim.time == pytest.approx(t0 + 1.5) and n == len(rec.strikes) >= 3 and sim.task is None
    sim.restore(snap)
    early = Recorder(stop_after=1)
    run_task(sim, early)
    assert early.calls[-1] == "result" and early.calls.count("after") < 3 and len(early.strikes) >= 1


def test_a_walk_task_is_the_loops_run(setup):
    cfg, weights, snap = setup
    a, b = WalkSimulation(cfg, weights), WalkSimulation(cfg, weights)
    a.run(2.0, log_every=5)
    run_task(b, Walk(2.0, log_every=5))
    assert np.array_equal(a.log_array(), b.log_array(), equal_nan=True) and a.strikes == b.strikes


def _push_by_hand(sim, snap, cfg, phase, force):
    sw = cfg.sweep
    sim.restore(snap)
    sim.ctrl.phase_reset = sim.ctrl.adaptation = True
    sim.push = NO_PUSH
    sim.run(2.0 * math.pi / max(sim.ctrl.omega_ref, 1.0) + 0.5, stop_at_phase=phase)
    if sim.fell:
        return False
    sim.push = Push.starting(sim.time, sw.push_duration_s, force)
    sim.run(sw.judge_s - sw.progress_window_s)
    if sim.fell:
        return False
    x1 = sim.physics.torso_x
    sim.run(sw.progress_window_s)
    return (not sim.fell) and sim.physics.torso_x - x1 >= sw.min_progress_m


@pytest.mark.parametrize("step", STEPS)
def test_a_push_trial_task_is_the_trial_by_hand(setup, step):
    cfg, weights, snap = setup
    a, b = WalkSimulation(cfg, weights, step=step), WalkSimulation(cfg, weights, step=step)
    for force in (2.0, 40.0):  # survived, fallen
        ok = run_task(a, PushTrial(snap, cfg, 1.2, force, "phase_reset"))
        assert ok == _push_by_hand(b, snap, cfg, 1.2, force) and ok == (force == 2.0)
        assert a.time == b.time and a.strikes == b.strikes and a.snapshot()["physics"].tolist() == \
            b.snapshot()["physics"].tolist()


def test_a_stumble_trial_task_is_the_stumble_by_hand(setup):
    cfg, weights, snap = setup
    a, b = WalkSimulation(cfg, weights), WalkSimulation(cfg, weights)
    ok = run_task(a, StumbleTrial(snap, cfg, 2.0, -0.5, "phase_reset"))  # a stumble it survives
    b.restore(snap)
    b.run(2.0 * math.pi / max(b.ctrl.omega_ref, 1.0) + 0.5, stop_at_phase=2.0)
    assert not b.fell
    c = begin(b, -0.5)
    hold(b, c, cfg.stumble.duration_s)
    assert not b.fell
    sw = cfg.sweep
    b.run(max(sw.judge_s - sw.progress_window_s - cfg.stumble.duration_s, 0.0))
    x1 = b.physics.torso_x
    b.run(sw.progress_window_s)
    assert ok and ok == ((not b.fell) and b.physics.torso_x - x1 >= sw.min_progress_m)
    assert a.time == b.time and a.strikes == b.strikes and not a.d.xfrc_applied.any()
