"""The closed loop: MuJoCo physics + first step + CPG controller + heel-strike detection.

``WalkSimulation`` can be advanced piecewise, snapshotted (physics state with
``mjSTATE_INTEGRATION``, bit-exact, plus the controller's and detector's state) and
restored, so that perturbation trials fork from one steady gait.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .config import Config
from .controller import CPGController
from .first_step import FirstStep
from .phase_reset import RIGHT, reset_phase
from .robot import Biped, build_model
from .weights import WeightFile

STATE_SIG = mujoco.mjtState.mjSTATE_INTEGRATION

LOG_COLUMNS = (
    ["time_s", "cpg_on", "phi_ref", "omega_ref"]
    + [f"phi_{j}" for j in ("L_HIP", "L_KNEE", "R_HIP", "R_KNEE")]
    + [f"des_{j}" for j in ("L_HIP", "L_KNEE", "R_HIP", "R_KNEE")]
    + [f"q_{j}" for j in ("L_HIP", "L_KNEE", "R_HIP", "R_KNEE")]
    + [f"tau_{j}" for j in ("L_HIP", "L_KNEE", "R_HIP", "R_KNEE")]
    + ["touch_L", "touch_R", "contact_L", "contact_R", "torso_x", "torso_z", "torso_pitch", "push_n"]
)


@dataclass
class Strike:
    time_s: float
    leg: str
    step_period_s: float | None
    omega_after: float
    phi_ref_before: float
    x_m: float


@dataclass
class Detector:
    """Heel strike from touch force: hysteresis, air time, refractory time, leading foot."""

    contact: list = field(default_factory=lambda: [True, True])
    off_time: list = field(default_factory=lambda: [None, None])
    last_time: float = -1e9
    last_leg: int = -1


class WalkSimulation:
    def __init__(self, cfg: Config, weights: WeightFile, seed: int | None = None):
        self.cfg = cfg
        self.bot = Biped(build_model(cfg.robot, cfg.sim.timestep_s))
        self.m, self.d = self.bot.model, self.bot.data
        self.dt = float(self.m.opt.timestep)
        self.ctrl = CPGController(cfg, weights, self.bot.torque_limit, self.dt)
        self.handover_phase = math.pi + cfg.cpg.reset_offset_rad
        self.script = FirstStep(cfg.first_step, self.ctrl.desired_at(self.handover_phase))
        seed = cfg.seed if seed is None else seed
        posture = list(self.script.initial)
        if seed:
            rng = np.random.default_rng(seed)
            posture = (np.array(posture) + cfg.sim.init_noise_rad * rng.standard_normal(4)).tolist()
            posture[1], posture[3] = max(posture[1], 0.0), max(posture[3], 0.0)
        self.bot.set_posture(*posture)
        self.z0 = float(self.m.body_pos[self.bot.torso_body][2])
        self.cpg_on = False
        self.t_cpg = None
        self.x_cpg = None
        self.det = Detector()
        self.strikes: list[Strike] = []
        self.fell = False
        self.fall_time = None
        self.fall_reason = ""
        self.push = (0.0, 0.0, 0.0)  # start, end, force (N, +x forward)
        self.rows: list[tuple] = []

    @property
    def time(self) -> float:
        return float(self.d.time)

    # ------------------------------------------------------------------ snapshot / fork
    def snapshot(self) -> dict:
        size = mujoco.mj_stateSize(self.m, STATE_SIG)
        buf = np.empty(size)
        mujoco.mj_getState(self.m, self.d, buf, STATE_SIG)
        det = self.det
        return {"physics": buf, "ctrl": self.ctrl.get_state(), "cpg_on": self.cpg_on, "t_cpg": self.t_cpg,
                "x_cpg": self.x_cpg, "det": (list(det.contact), list(det.off_time), det.last_time, det.last_leg),
                "n_strikes": len(self.strikes)}

    def restore(self, snap: dict) -> None:
        mujoco.mj_setState(self.m, self.d, snap["physics"], STATE_SIG)
        mujoco.mj_forward(self.m, self.d)
        self.ctrl.set_state(snap["ctrl"])
        self.cpg_on, self.t_cpg, self.x_cpg = snap["cpg_on"], snap["t_cpg"], snap["x_cpg"]
        c, o, lt, ll = snap["det"]
        self.det = Detector(list(c), list(o), lt, ll)
        del self.strikes[snap["n_strikes"]:]
        self.fell, self.fall_time, self.fall_reason = False, None, ""
        self.d.xfrc_applied[:] = 0.0

    # ------------------------------------------------------------------ events
    def _on_strike(self, leg: int, t: float, x: float) -> None:
        det = self.det
        ctrl = self.ctrl
        phi_before = ctrl.phi_ref
        period = None
        if not self.cpg_on:
            if leg != RIGHT or t < self.script.lift_s:
                return
            self.cpg_on, self.t_cpg, self.x_cpg = True, t, x
            ctrl.start(reset_phase(RIGHT, self.cfg.cpg.reset_offset_rad))
            phi_before = float("nan")
        else:
            if det.last_leg >= 0 and det.last_leg != leg:
                period = t - det.last_time
            ctrl.heel_strike(leg, period)
        det.last_time, det.last_leg = t, leg
        self.strikes.append(Strike(t, "L" if leg == 0 else "R", period, ctrl.omega_ref, phi_before, x))

    # ------------------------------------------------------------------ the loop
    def run(self, duration: float, log_every: int | None = None, stop_on_fall: bool = True,
            progress=None) -> None:
        """Advance ``duration`` seconds (or until a fall); log a row every ``log_every`` steps."""
        m, d, ctrl, bot = self.m, self.d, self.ctrl, self.bot
        cfg = self.cfg
        hs = cfg.heel_strike
        on_thr, off_thr, min_air, refr, lead = hs.on_threshold_n, hs.off_threshold_n, hs.min_air_s, hs.refractory_s, hs.must_lead
        fall_h, fall_p = cfg.sim.fall_height_m, cfg.sim.fall_pitch_rad
        z0 = self.z0
        qpos, qvel, sens, ctrl_out = d.qpos, d.qvel, d.sensordata, d.ctrl
        site_xpos = d.site_xpos
        xfrc = d.xfrc_applied
        torso = bot.torso_body
        ta, tb = bot.touch_adr
        fa, fb = bot.foot_site
        g0, g1, g2, g3 = (float(x) for x in bot.gear)
        script = self.script
        det = self.det
        step = mujoco.mj_step
        rows = self.rows
        n_steps = int(round(duration / self.dt))
        p_start, p_end, p_force = self.push
        pushing = False
        tau = (0.0, 0.0, 0.0, 0.0)
        report_every = max(1, n_steps // 200)
        for k in range(n_steps):
            t = d.time
            q = qpos.tolist()
            v = qvel.tolist()
            f_l, f_r = sens[ta], sens[tb]
            # heel-strike detection (hysteresis, air time, refractory, leading foot)
            for leg, force in ((0, f_l), (1, f_r)):
                if det.contact[leg]:
                    if force < off_thr:
                        det.contact[leg] = False
                        det.off_time[leg] = t
                elif force > on_thr:
                    det.contact[leg] = True
                    off = det.off_time[leg]
                    if off is not None and t - off >= min_air and t - det.last_time >= refr:
                        x_me = site_xpos[fa if leg == 0 else fb, 0]
                        x_other = site_xpos[fb if leg == 0 else fa, 0]
                        if not lead or x_me > x_other:
                            self._on_strike(leg, t, float(x_me))
            if self.cpg_on:
                tau = ctrl.step(q[3], q[4], q[5], q[6], v[3], v[4], v[5], v[6])
            else:
                if t > script.end_s + cfg.first_step.timeout_s:
                    self._fall(t, "the first step never landed ahead")
                    break
                target, target_v = script.target(t)
                tau = ctrl.pd(target, target_v, q[3:7], v[3:7])
            ctrl_out[0] = tau[0] / g0
            ctrl_out[1] = tau[1] / g1
            ctrl_out[2] = tau[2] / g2
            ctrl_out[3] = tau[3] / g3
            if p_end > 0:
                now = p_start <= t < p_end
                if now != pushing:
                    xfrc[torso, 0] = p_force if now else 0.0
                    pushing = now
            if log_every and k % log_every == 0:
                self._log(t, q, tau, f_l, f_r, p_force if pushing else 0.0)
            step(m, d)
            z = q[1] + z0
            if z < fall_h or q[2] > fall_p or q[2] < -fall_p or z != z:
                self._fall(t, "torso too low" if z >= fall_h or z != z else "torso fell")
                if stop_on_fall:
                    break
            if progress is not None and k % report_every == 0:
                progress(d.time)
        if pushing:
            xfrc[torso, 0] = 0.0
        if progress is not None:
            progress(d.time)

    def _fall(self, t: float, reason: str) -> None:
        if not self.fell:
            self.fell, self.fall_time, self.fall_reason = True, float(t), reason

    def _log(self, t, q, tau, f_l, f_r, push) -> None:
        c = self.ctrl
        if self.cpg_on:
            des = c.y
            phases = c.phi
        else:
            des = self.script.target(t)[0]
            phases = (math.nan,) * 4
        det = self.det
        self.rows.append((t, self.cpg_on, c.phi_ref if self.cpg_on else math.nan, c.omega_ref, *phases, *des,
                          q[3], q[4], q[5], q[6], *tau, f_l, f_r, det.contact[0], det.contact[1],
                          q[0], q[1] + self.z0, q[2], push))

    # ------------------------------------------------------------------ results
    def log_array(self) -> np.ndarray:
        return np.array(self.rows, dtype=float).reshape(-1, len(LOG_COLUMNS))

    def step_periods(self) -> np.ndarray:
        return np.array([s.step_period_s for s in self.strikes if s.step_period_s is not None])

    def forward_speed(self) -> float:
        if self.t_cpg is None or self.time <= self.t_cpg:
            return 0.0
        return (float(self.d.qpos[0]) - self.x_cpg) / (self.time - self.t_cpg)
