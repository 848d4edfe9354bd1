"""`biped walk --view`: the display check, and the real-time loop with a stand-in for MuJoCo's viewer.

The real viewer needs a display; set BIPEDCLI_TEST_VIEWER=1 (with DISPLAY, e.g. under Xvfb) to open it once.
"""

import contextlib
import os
import sys
import types

import numpy as np
import pytest
from conftest import BUNDLED_DEMO

from bipedcli.cli import viewer
from bipedcli.experiments.walk import run_walk
from bipedcli.infra.errors import BipedError
from bipedcli.inputs.demonstration import load_demonstration
from bipedcli.inputs.learn import learn
from bipedcli.settings.config import load_config


@pytest.fixture(scope="module")
def weights():
    cfg = load_config()
    return learn(cfg, load_demonstration(BUNDLED_DEMO, cfg.demo)).weights


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the DISPLAY check is Linux's")
def test_check_display_refuses_without_a_display(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(BipedError, match="needs a display") as exc:
        viewer.check_display()
    assert "\n" not in str(exc.value)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="X11 only")
def test_check_display_refuses_a_display_that_is_not_there(monkeypatch):
    pytest.importorskip("glfw")
    monkeypatch.setenv("DISPLAY", ":4321")
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(BipedError, match="cannot open") as exc:
        viewer.check_display()
    assert "\n" not in str(exc.value)


class FakeViewer:
    """What view_walk uses of mujoco.viewer's Handle; 'closes' after ``frames`` syncs."""

    def __init__(self, frames=None):
        self.frames, self.syncs, self.closed = frames, 0, False
        self.cam = types.SimpleNamespace()

    def lock(self):
        return contextlib.nullcontext()

    def sync(self):
        self.syncs += 1

    def is_running(self):
        return not self.closed and (self.frames is None or self.syncs < self.frames)

    def close(self):
        self.closed = True


@pytest.fixture
def fake(monkeypatch):
    """A stand-in viewer, and a clock that only its sleeps advance (summed): the test does not depend on how fast
    this machine simulates (the loop waits for real time; here simulating takes no time at all)."""
    state = {"viewer": None, "slept": 0.0, "frames": None}

    def launch(m, d):
        state["viewer"] = FakeViewer(state["frames"])
        return state["viewer"], []

    def sleep(s):
        state["slept"] += s

    clock = types.SimpleNamespace(perf_counter=lambda: state["slept"], sleep=sleep)
    monkeypatch.setattr(viewer, "_launch", launch)
    monkeypatch.setattr(viewer, "time", clock)
    monkeypatch.setattr(viewer, "HOLD_AFTER_FALL_S", 0.2)
    return state


@pytest.mark.slow
def test_view_walk_logs_what_run_walk_logs_and_keeps_real_time(weights, fake):
    cfg = load_config()
    res = viewer.view_walk(cfg, weights, duration=2.0)
    ref = run_walk(cfg, weights, duration=2.0)
    assert np.array_equal(res.timeseries.to_numpy(float), ref.timeseries.to_numpy(float), equal_nan=True)
    assert res.summary["n_steps"] == ref.summary["n_steps"] and res.summary["viewer"]["stopped"] == "duration"
    assert res.summary["sim_time_s"] == pytest.approx(2.0)
    v = fake["viewer"]
    assert v.closed and v.cam.trackbodyid == res.sim.m.body("torso").id
    assert 2.0 * viewer.FPS * 0.8 <= v.syncs <= 2.0 * viewer.FPS * 1.2  # about 60 frames a second
    assert 1.9 < fake["slept"] <= 2.0  # simulating took no (clock) time: the loop waited for real time
    assert res.summary["wall_time_s"] == pytest.approx(2.0, abs=0.3)


@pytest.mark.slow
def test_view_walk_stops_when_the_window_closes(weights, fake):
    fake["frames"] = 30
    res = viewer.view_walk(load_config(), weights, duration=5.0)
    assert res.summary["viewer"]["stopped"] == "window closed"
    assert 0.3 < res.summary["sim_time_s"] < 0.6 and not res.summary["fell"]


@pytest.mark.slow
def test_view_walk_stops_when_the_robot_falls(weights, fake):
    res = viewer.view_walk(load_config(None, ["pd.kp_knee=1"]), weights, duration=5.0)
    assert res.summary["fell"] and res.summary["viewer"]["stopped"] == "fell"
    assert res.summary["sim_time_s"] < 5.0


@pytest.mark.slow
@pytest.mark.skipif(not os.environ.get("BIPEDCLI_TEST_VIEWER"), reason="opens a window: set BIPEDCLI_TEST_VIEWER=1")
def test_the_real_viewer(weights):
    viewer.check_display()
    res = viewer.view_walk(load_config(), weights, duration=1.0)
    assert res.summary["viewer"]["stopped"] == "duration" and len(res.timeseries) == 200
