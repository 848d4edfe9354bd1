"""The stumble: the swing foot caught for a moment, swept over the reference phase and size like the push.

The paper's future work names perturbations such as stumbling (against them: phase-dependent resetting); it
runs no stumble, so what is applied is ours (``settings.stumble_section``, every field marked). A trial forks from the push
sweep's snapshot of the converged gait and walks on until phi_ref reaches the phase, as a push trial does.
There the **swinging foot** is chosen (``swing_leg``): the one foot off the ground by the heel-strike
detector's contact state; if both feet are down or both are up, the leg that the reference phase swings
(after a heel strike of the left leg, phi_ref - alpha in [0, pi), the right one; else the left). On that
foot's body (``Physics.foot_body``: the body that carries the foot's geom, biped5's shank, biped7's foot) a
horizontal force **against the walking direction** (-x, N) acts for ``stumble.duration_s`` at the foot's
site (a wrench on the body: the force and its moment about the body's centre of mass, refreshed every
``REFRESH_S`` as the foot moves). Survival is the push's (``sweep.judge_s`` from the stumble's start,
forward progress over the last ``sweep.progress_window_s``); with and without phase resetting as there.

A trial is a task (``StumbleTrial``, ``sim.task``): its stages (the approach, the hold in REFRESH_S stretches,
the walk on, the progress window) are the loop's stretches. The series machinery is the push sweep's
(``experiments.sweep``: ``run_sweep`` with ``trial_fn = stumble_trial``), on ``stumble_config(cfg)``: the push's
search keys replaced by ``stumble.*`` and one direction, backward (the table's forces are negative: against the
walk).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from bipedcli.core.phase_reset import LEFT, RIGHT
from bipedcli.core.weights import WeightFile
from bipedcli.experiments import sweep
from bipedcli.experiments.stumble_summary import StumbleSummary
from bipedcli.experiments.trials import approach, begin_trial
from bipedcli.robot.model import build_model
from bipedcli.settings.config import Config, SweepConfig
from bipedcli.sim.loop import WalkSimulation
from bipedcli.sim.records import condition_name
from bipedcli.sim.task import Stretch, Task, run_task

REFRESH_S = 0.01  # the wrench's moment arm (foot site - body's centre of mass) is recomputed this often
DIRECTION = "backward"  # against the walking direction: the foot held back


@dataclass(frozen=True)
class Catch:
    """Where and how one stumble acts: the leg (0 left, 1 right), its foot, the body the force is on."""

    leg: int
    foot: str  # the foot's name in the model (geom, site, touch sensor)
    body: int  # the MuJoCo body id the wrench is applied to
    in_air: bool  # the foot is off the ground at the stumble's start (the detector's contact state)
    chosen_by: str  # "contact" (the one foot off the ground) or "reference phase" (both down, or both up)
    force_n: float  # along x (negative: against the walk)
    t0: float


def swing_leg(sim: WalkSimulation) -> tuple[int, bool, str]:
    """(leg, is it in the air, chosen by "contact" or "reference phase") at the current instant."""
    contact = list(sim.det.contact)
    off = [leg for leg in (LEFT, RIGHT) if not contact[leg]]
    if len(off) == 1:
        return off[0], True, "contact"
    from_reset = (sim.ctrl.phi_ref - sim.cfg.cpg.reset_offset_rad) % (2 * math.pi)
    leg = RIGHT if from_reset < math.pi else LEFT  # phi_ref = alpha at a left heel strike: the right leg swings
    return leg, not contact[leg], "reference phase"


def wrench(sim: WalkSimulation, c: Catch) -> np.ndarray:
    """The catch's wrench: the force at the foot's site, as force + moment about the body's COM."""
    ph = sim.physics
    f = np.array([c.force_n, 0.0, 0.0])
    arm = ph.foot_site_position(c.leg) - ph.body_com(c.body)
    return np.concatenate([f, np.cross(arm, f)])


def begin(sim: WalkSimulation, force: float) -> Catch:
    """Choose the swinging foot now and put the stumble's force on its body."""
    leg, in_air, by = swing_leg(sim)
    foot = sim.desc.legs[leg].foot
    c = Catch(leg, foot, sim.physics.foot_body(leg), in_air, by, float(force), sim.time)
    sim.physics.apply_wrench(c.body, wrench(sim, c))
    return c


def holding(sim: WalkSimulation, c: Catch, duration: float):
    """The stretches of a stumble's hold (a generator): before each, the wrench refreshed (its moment arm, every
    REFRESH_S), while the robot stands, for ``duration``; once exhausted, the force is off."""
    n = int(round(duration / sim.dt))
    chunk = max(1, int(round(REFRESH_S / sim.dt)))
    done = 0
    while done < n and not sim.fell:
        k = min(chunk, n - done)
        sim.physics.apply_wrench(c.body, wrench(sim, c))
        yield Stretch(k * sim.dt)
        done += k
    sim.physics.clear_wrench(c.body)


def hold(sim: WalkSimulation, c: Catch, duration: float) -> None:
    """Walk on ``duration`` with the force on, its moment arm refreshed every REFRESH_S; then the force off."""
    for st in holding(sim, c, duration):
        sim.run(st.duration_s)


class StumbleTrial(Task):
    """One stumble: from the snapshot under the condition, walk to phi_ref = the phase (as a push trial does),
    catch the swinging foot (``begin``, ``holding``) for ``stumble.duration_s``, walk on and judge as the push
    (``result``: True if the robot keeps walking forward)."""

    APPROACH, HOLD, WALK_ON, WINDOW, JUDGED = range(5)

    def __init__(self, snap: dict, cfg: Config, phase: float, force: float, condition: str):
        self.snap, self.sw, self.dur = snap, cfg.sweep, cfg.stumble.duration_s
        self.phase, self.force, self.condition = phase, force, condition

    def initialize_episode(self, sim: WalkSimulation) -> None:
        begin_trial(sim, self.snap, self.condition)
        self.stage, self.catch, self.hold, self.x1 = self.APPROACH, None, None, None

    def before_step(self, sim: WalkSimulation) -> Stretch | None:
        sw = self.sw
        if self.stage == self.APPROACH:
            return approach(sim, self.phase)
        if self.stage == self.HOLD:
            if self.catch is None:
                self.catch = begin(sim, self.force)
                self.hold = holding(sim, self.catch, self.dur)
            st = next(self.hold, None)
            if st is not None:
                return st
            self.stage = self.WALK_ON
        if self.stage == self.WALK_ON:
            return Stretch(max(sw.judge_s - sw.progress_window_s - self.dur, 0.0))
        if self.stage == self.WINDOW:
            self.x1 = sim.physics.torso_x
            return Stretch(sw.progress_window_s)
        return None

    def after_step(self, sim: WalkSimulation) -> None:
        if self.stage != self.HOLD:  # the hold moves on by itself, once its stretches are done
            self.stage += 1

    def result(self, sim: WalkSimulation) -> bool:
        if self.stage == self.HOLD and self.hold is not None:
            for _ in self.hold:  # fell during the hold: the force off (the generator's end)
                pass
        if self.stage < self.JUDGED:
            return False
        return (not sim.fell) and sim.physics.torso_x - self.x1 >= self.sw.min_progress_m


def stumble_trial(sim: WalkSimulation, snap: dict, cfg: Config, phase: float, force: float, condition: str) -> bool:
    """One stumble (``sweep.trial``'s signature; ``force`` in N along x, negative: against the walk): does the
    robot keep walking forward? (the ``StumbleTrial`` task)"""
    return run_task(sim, StumbleTrial(snap, cfg, phase, force, condition))


def _walk_to(sim: WalkSimulation, snap: dict, phase: float, condition: str) -> None:
    """From the snapshot to phi_ref = ``phase``, as a trial gets there (``trials.begin_trial``, ``approach``)."""
    begin_trial(sim, snap, condition)
    st = approach(sim, phase)
    sim.run(st.duration_s, stop_at_phase=st.stop_at_phase)


def catch_at(sim: WalkSimulation, snap: dict, phase: float, condition: str) -> Catch | None:
    """The catch a stumble at ``phase`` gets (which foot, in the air or not); None if the walk falls first."""
    _walk_to(sim, snap, phase, condition)
    if sim.fell:
        return None
    leg, in_air, by = swing_leg(sim)
    foot = sim.desc.legs[leg].foot
    return Catch(leg, foot, sim.physics.foot_body(leg), in_air, by, 0.0, sim.time)


# --------------------------------------------------------------------------- the sweep
def stumble_config(cfg: Config) -> Config:
    """The config the series machinery runs: the push's search replaced by the stumble's, one direction."""
    st = cfg.stumble
    swept = SweepConfig.model_validate({**cfg.sweep.model_dump(), "force_max_n": st.force_max_n,
                                        "coarse_step_n": st.coarse_step_n, "resolution_n": st.resolution_n,
                                        "directions": [DIRECTION]})
    return cfg.model_copy(update={"sweep": swept})


def fingerprint(cfg: Config, weights: WeightFile) -> str:
    """What a stumble sweep's results depend on: the push's fingerprint of its config, the stumble section."""
    blob = json.dumps(["stumble", sweep.fingerprint(stumble_config(cfg), weights),
                       cfg.stumble.model_dump(mode="json")], sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def body_weight_n(cfg: Config) -> float:
    """The robot's weight (N): its bodies' mass (the boom's armature has none) times |g|."""
    m = build_model(cfg.robot, cfg.sim.timestep_s, cfg.pd, terrain=cfg.terrain)
    return float(mujoco.mj_getTotalmass(m) * np.linalg.norm(m.opt.gravity))


def run_stumble(cfg: Config, weights: WeightFile, out, executor=None, workers: int = 1, progress=None,
                in_flight: int | None = None):
    """Run (or resume) the stumble sweep into ``out``: (summary, table), the table with the caught foot."""
    scfg = stumble_config(cfg)
    summary, df = sweep.run_sweep(scfg, weights, out, executor=executor, workers=workers, progress=progress,
                                  in_flight=in_flight, trial_fn=stumble_trial, fp=fingerprint(cfg, weights))
    bw = body_weight_n(cfg)
    df = with_catches(scfg, weights, df, bw)
    return StumbleSummary.of(cfg, summary, df, bw).to_dict(), df


def with_catches(cfg: Config, weights: WeightFile, df, bw: float):
    """The table plus which foot each phase's stumble caught, whether it was in the air, and the force in body
    weights (one walk to each phase per condition, from the same snapshot as the trials)."""
    sim = WalkSimulation(cfg, weights)
    snap = sweep.make_snapshot(cfg, weights)
    rows = []
    for ph, reset in zip(df["phase_rad"], df["phase_reset"]):
        c = catch_at(sim, snap, float(ph), condition_name(reset))
        rows.append((c.foot if c else None, c.in_air if c else None, c.chosen_by if c else None))
    df = df.copy()
    df["foot"] = [r[0] for r in rows]
    df["foot_in_air"] = [r[1] for r in rows]
    df["chosen_by"] = [r[2] for r in rows]
    df["max_force_bw"] = df["max_force_n"] / bw
    return df
