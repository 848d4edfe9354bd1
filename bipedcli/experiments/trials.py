"""The push sweep's episodes as tasks (``sim.task``): the warm-up to the converged gait, and one push trial.

``Warmup``: walk from standing at least ``sweep.warmup_s``; then, with ``sweep.warmup_tolerance`` set, on in
``WARMUP_CHUNK_S`` pieces until omega's relative change over the last 20 steps is below the tolerance (an
error if that has not happened by ``sweep.warmup_max_s``, or if the robot falls). ``PushTrial``: from the
warm-up's snapshot under a condition, walk to phi_ref = the phase (``approach``), push the torso for
``sweep.push_duration_s``, and judge: not fallen and ``sweep.min_progress_m`` forward over the last
``sweep.progress_window_s`` of ``sweep.judge_s`` from the push's start. ``experiments.sweep`` runs them
(``make_snapshot``, ``trial``); ``experiments.stumble.StumbleTrial`` shares the approach.
"""

from __future__ import annotations

import math

from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import Config
from bipedcli.sim.records import NO_PUSH, Push, TrialCondition
from bipedcli.sim.task import Stretch, Task

WARMUP_CHUNK_S = 0.5  # after warmup_s, convergence is checked this often


def omega_change(sim) -> float | None:
    """omega_ref's relative change over the last 20 heel strikes (None: fewer than 21)."""
    om = [s.omega_after for s in sim.strikes]
    return abs(om[-1] - om[-21]) / abs(om[-1]) if len(om) > 20 and om[-1] else None


class Warmup(Task):
    """The walk from standing to the converged gait the trials fork from (see the module docstring)."""

    def __init__(self, cfg: Config):
        self.sw = cfg.sweep
        self.started = False

    def before_step(self, sim) -> Stretch | None:
        sw = self.sw
        if not self.started:
            self.started = True
            return Stretch(sw.warmup_s)
        if sw.warmup_tolerance is None:
            return None
        ch = omega_change(sim)
        if ch is not None and ch < sw.warmup_tolerance:
            return None
        if sim.time >= sw.warmup_max_s - 1e-9:
            now = "fewer than 21 steps" if ch is None else f"omega changed {100 * ch:.2f}%"
            raise BipedError(f"the gait did not converge in the sweep's warm-up: after sweep.warmup_max_s = "
                             f"{sw.warmup_max_s:g} s {now} over the last 20 steps (sweep.warmup_tolerance "
                             f"{100 * sw.warmup_tolerance:g}%); raise one of them, or set "
                             f"sweep.warmup_tolerance: null for a fixed warm-up of sweep.warmup_s")
        return Stretch(min(WARMUP_CHUNK_S, sw.warmup_max_s - sim.time))

    def after_step(self, sim) -> None:
        if sim.fell:
            raise BipedError(f"the robot fell during the sweep's warm-up walk (t = {sim.fall_time:.2f} s): "
                             "nothing to push; check the walk config with `biped walk` first")

    def should_stop(self, sim) -> bool:
        return False  # a fall is an error (after_step)


def begin_trial(sim, snap: dict, condition: str) -> None:
    """A trial's start: the snapshot restored, the condition on the controller, no push."""
    sim.restore(snap)
    TrialCondition.named(condition).apply(sim.ctrl)
    sim.push = NO_PUSH


def approach(sim, phase: float) -> Stretch:
    """From the snapshot to phi_ref = ``phase`` (the next time; at most a stride and a half second)."""
    return Stretch(2.0 * math.pi / max(sim.ctrl.omega_ref, 1.0) + 0.5, stop_at_phase=phase)


class PushTrial(Task):
    """One push: does the robot keep walking forward? (``result``: True if it does)."""

    APPROACH, PUSHED, WINDOW, JUDGED = range(4)

    def __init__(self, snap: dict, cfg: Config, phase: float, force: float, condition: str):
        self.snap, self.sw, self.phase, self.force, self.condition = snap, cfg.sweep, phase, force, condition
        self.stage = self.APPROACH
        self.x1: float | None = None  # the torso's x at the start of the progress window

    def initialize_episode(self, sim) -> None:
        begin_trial(sim, self.snap, self.condition)
        self.stage, self.x1 = self.APPROACH, None

    def before_step(self, sim) -> Stretch | None:
        sw = self.sw
        if self.stage == self.APPROACH:
            return approach(sim, self.phase)
        if self.stage == self.PUSHED:
            sim.push = Push.starting(sim.time, sw.push_duration_s, self.force)
            return Stretch(sw.judge_s - sw.progress_window_s)
        if self.stage == self.WINDOW:
            self.x1 = sim.physics.torso_x
            return Stretch(sw.progress_window_s)
        return None

    def after_step(self, sim) -> None:
        self.stage += 1

    def result(self, sim) -> bool:
        if self.stage < self.JUDGED:  # fell before the progress window
            return False
        sim.push = NO_PUSH
        return (not sim.fell) and sim.physics.torso_x - self.x1 >= self.sw.min_progress_m
