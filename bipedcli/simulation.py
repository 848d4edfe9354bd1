"""The closed loop: MuJoCo physics + first step + CPG controller + heel-strike detection.

``WalkSimulation`` can be advanced piecewise, snapshotted (physics state with
``mjSTATE_INTEGRATION``, bit-exact, plus the controller's and detector's state) and
restored, so that perturbation trials fork from one steady gait.
"""

from __future__ import annotations

import ctypes
import glob
import math
import os
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .config import Config
from .controller import CPGController
from .dmp import TWO_PI
from .first_step import FirstStep
from .phase_reset import RIGHT, reset_phase
from .robot import Biped, build_model
from .weights import WeightFile

STATE_SIG = mujoco.mjtState.mjSTATE_INTEGRATION


def _load_kernel():
    """The C kernel of the loop (bipedcli/_cpgloop.c) and mj_step's address, or None (pure Python)."""
    if os.environ.get("BIPEDCLI_PURE_PYTHON"):
        return None
    try:
        from . import _cpgloop  # noqa: F401  (built by pip install; optional)

        lib = ctypes.CDLL(_cpgloop.__file__)
        libs = sorted(glob.glob(os.path.join(os.path.dirname(mujoco.__file__), "libmujoco.so*")))
        step = ctypes.cast(ctypes.CDLL(libs[0]).mj_step, ctypes.c_void_p).value
    except (ImportError, OSError, IndexError, AttributeError):
        return None
    fn = lib.biped_cpg_run
    dp = ctypes.POINTER(ctypes.c_double)
    fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, dp, dp, dp, dp, dp, dp, dp, dp, dp,
                   ctypes.c_long, ctypes.c_long, ctypes.POINTER(ctypes.c_long)]
    fn.restype = ctypes.c_int
    return fn, step


KERNEL = _load_kernel()
K_DONE, K_EVENT, K_FALL_LOW, K_FALL_PITCH, K_STOP = range(5)


class _KernelCall:
    """Arguments of one run() for the C kernel: parameters, state buffer, tables, pointers."""

    def __init__(self, sim: "WalkSimulation", stop_pr: float | None, log_every: int | None):
        c, bot, d, m = sim.ctrl, sim.bot, sim.d, sim.m
        cfg = sim.cfg
        ck, cd = [float(x) for x in bot.ctrl_kp], [float(x) for x in bot.ctrl_kd]
        p_start, p_end, _ = sim.push
        params = [c.dt, c.dt * c.kappa, c.dt * c.k_ref, c.mu, c.r0, c.alpha_z, c.beta_z,
                  *(c.beta_z * y for y in c.y_m), *ck, *cd, c.table_n / TWO_PI,
                  cfg.heel_strike.on_threshold_n, cfg.heel_strike.off_threshold_n, sim.z0,
                  cfg.sim.fall_height_m, cfg.sim.fall_pitch_rad, p_start, p_end,
                  0.0 if stop_pr is None else stop_pr, 0.0 if stop_pr is None else 1.0,
                  float(bot.touch_adr[0]), float(bot.touch_adr[1]), float(log_every or 0)]
        dp = ctypes.POINTER(ctypes.c_double)
        self.arrays = [np.array(params, float), np.zeros(24)] + c.g_arrays
        self.S = self.arrays[1]
        ptr = [a.ctypes.data_as(dp) for a in self.arrays]
        self.ptr = [d.qpos.ctypes.data_as(dp), d.sensordata.ctypes.data_as(dp), d.ctrl.ctypes.data_as(dp)] + ptr
        self.done = ctypes.c_long(0)
        self.done_ref = ctypes.byref(self.done)
        self.fn, self.step = KERNEL
        self.m, self.d = m._address, d._address

    def __call__(self, k0: int, n: int) -> tuple[int, int]:
        code = self.fn(self.step, self.m, self.d, *self.ptr, k0, n, self.done_ref)
        return code, self.done.value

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
        self.bot = Biped(build_model(cfg.robot, cfg.sim.timestep_s, cfg.pd))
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
            progress=None, reference: bool = False, stop_at_phase: float | None = None) -> None:
        """Advance ``duration`` seconds (or until a fall); log a row every ``log_every`` steps.

        ``stop_at_phase``: stop as soon as phi_ref reaches this phase (mod 2 pi, the next time).

        The CPG update is ``CPGController.step`` fused into this loop with its state in
        local variables (the same arithmetic in the same order; a test checks that
        ``reference=True``, which calls ``CPGController.step``, gives identical results).
        Where the C kernel is built (``_cpgloop.c``) it runs the iterations in which only
        the CPG and the physics act; this loop runs the others (tested bit-identical).
        """
        m, d, ctrl, bot = self.m, self.d, self.ctrl, self.bot
        cfg = self.cfg
        hs = cfg.heel_strike
        on_thr, off_thr, min_air, refr, lead = hs.on_threshold_n, hs.off_threshold_n, hs.min_air_s, hs.refractory_s, hs.must_lead
        fall_h, fall_p = cfg.sim.fall_height_m, cfg.sim.fall_pitch_rad
        z_off = self.z0
        qpos, qvel, sens, u_out = d.qpos, d.qvel, d.sensordata, d.ctrl
        site_xpos = d.site_xpos
        xfrc = d.xfrc_applied
        torso = bot.torso_body
        ta, tb = bot.touch_adr
        fa, fb = bot.foot_site
        ckl, cdl = [float(x) for x in bot.ctrl_kp], [float(x) for x in bot.ctrl_kd]
        ck0, ck1, ck2, ck3 = ckl
        cd0, cd1, cd2, cd3 = cdl
        script = self.script
        script_end = script.end_s + cfg.first_step.timeout_s
        det = self.det
        contact = det.contact
        off_time = det.off_time
        mj_step = mujoco.mj_step
        n_steps = int(round(duration / self.dt))
        p_start, p_end, p_force = self.push
        pushing = False
        report_every = max(1, n_steps // 200)
        sin = math.sin
        # controller constants
        dt = ctrl.dt
        kap, kref, mu, rr0 = ctrl.kappa, ctrl.k_ref, ctrl.mu, ctrl.r0
        az, bz = ctrl.alpha_z, ctrl.beta_z
        g0, g1, g2, g3 = ctrl.g
        scale = ctrl.table_n / TWO_PI
        pi = math.pi
        dtk, dtr = dt * kap, dt * kref
        bzym0, bzym1, bzym2, bzym3 = (bz * y for y in ctrl.y_m)

        def load():
            c = ctrl
            return (*c.phi, *c.omega, c.phi_ref, c.omega_ref, c.r, *c.y, *c.z)

        def store(st):
            c = ctrl
            c.phi, c.omega = list(st[0:4]), list(st[4:8])
            c.phi_ref, c.omega_ref, c.r = st[8:11]
            c.y, c.z, c.yd = list(st[11:15]), list(st[15:19]), list(st[19:23])

        (p0, p1, p2, p3, w0, w1, w2, w3, pr, wr, r, y0, y1, y2, y3, z0, z1, z2, z3) = load()
        yd0, yd1, yd2, yd3 = ctrl.yd
        cpg_on = self.cpg_on
        stop_pr = None
        if stop_at_phase is not None:
            stop_pr = pr + (stop_at_phase - pr) % TWO_PI
            if stop_pr - pr < 1e-9:
                stop_pr += TWO_PI
        dtw = dt * w0
        dtwaz = dtw * az
        t = d.time
        fast = KERNEL is not None and not reference
        if fast:
            kern = _KernelCall(self, stop_pr, log_every)
        k = 0
        while k < n_steps:
            if fast and cpg_on:
                # the C kernel runs the iterations in which nothing but the CPG happens (see _cpgloop.c)
                chunk = n_steps - k if progress is None else min(n_steps - k, report_every - k % report_every)
                kern.S[:] = (p0, p1, p2, p3, w0, pr, wr, r, y0, y1, y2, y3, z0, z1, z2, z3, yd0, yd1, yd2, yd3,
                             t, contact[0], contact[1], pushing)
                code, n_done = kern(k, chunk)
                (p0, p1, p2, p3, _, pr, _, r, y0, y1, y2, y3, z0, z1, z2, z3, yd0, yd1, yd2, yd3,
                 t_kernel) = kern.S.tolist()[0:21]
                k += n_done
                t = d.time
                if code == K_FALL_LOW or code == K_FALL_PITCH:
                    self._fall(t_kernel, "torso too low" if code == K_FALL_LOW else "torso pitched over")
                    if stop_on_fall:
                        break
                    continue
                if code == K_STOP:
                    break
                if code == K_DONE:
                    if progress is not None:
                        progress(d.time)
                    continue
                if k >= n_steps:
                    break
            q = qpos.tolist()
            touch = sens.tolist()
            f_l = touch[ta]
            f_r = touch[tb]
            # heel-strike detection (hysteresis, air time, refractory, leading foot); rarely past the first test
            if contact[0] != (f_l > off_thr if contact[0] else f_l > on_thr) or \
                    contact[1] != (f_r > off_thr if contact[1] else f_r > on_thr):
                for leg in (0, 1):
                    force = f_l if leg == 0 else f_r
                    if contact[leg]:
                        if force < off_thr:
                            contact[leg] = False
                            off_time[leg] = t
                    elif force > on_thr:
                        contact[leg] = True
                        off = off_time[leg]
                        if off is not None and t - off >= min_air and t - det.last_time >= refr:
                            x_me = site_xpos[fa if leg == 0 else fb, 0]
                            if not lead or x_me > site_xpos[fb if leg == 0 else fa, 0]:
                                if cpg_on and not reference:
                                    store((p0, p1, p2, p3, w0, w1, w2, w3, pr, wr, r, y0, y1, y2, y3,
                                           z0, z1, z2, z3, yd0, yd1, yd2, yd3))
                                self._on_strike(leg, t, float(x_me))
                                (p0, p1, p2, p3, w0, w1, w2, w3, pr, wr, r, y0, y1, y2, y3,
                                 z0, z1, z2, z3) = load()
                                yd0, yd1, yd2, yd3 = ctrl.yd
                                cpg_on = self.cpg_on
                                dtw = dt * w0
                                dtwaz = dtw * az
            if cpg_on and reference:
                ctrl.step()
                for i in range(4):
                    u_out[i] = ckl[i] * ctrl.y[i] + cdl[i] * ctrl.yd[i]
            elif cpg_on:
                # ---- CPGController.step, fused: eq 10-11, reference coupling, eq 2, eq 4-5, PD
                s01, s02, s03 = sin(p1 - p0), sin(p2 - p0), sin(p3 - p0)
                s12, s13, s23 = sin(p2 - p1), sin(p3 - p1), sin(p3 - p2)
                pr_pi = pr + pi
                p0, p1, p2, p3 = (p0 + (dtw + dtk * (s01 - s02 - s03) + dtr * sin(pr - p0)),
                                  p1 + (dtw + dtk * (-s01 - s12 - s13) + dtr * sin(pr - p1)),
                                  p2 + (dtw + dtk * (s02 + s12 + s23) + dtr * sin(pr_pi - p2)),
                                  p3 + (dtw + dtk * (s03 + s13 - s23) + dtr * sin(pr_pi - p3)))
                pr = pr + dt * wr
                r = r + dtw * (-mu * (r - rr0))
                x = (p0 % TWO_PI) * scale
                i = int(x)
                f = r * (g0[i] + (x - i) * (g0[i + 1] - g0[i]))
                yd0 = w0 * (z0 + f)
                z0 = z0 + dtwaz * (bzym0 - bz * y0 - z0)
                y0 += dt * yd0
                x = (p1 % TWO_PI) * scale
                i = int(x)
                f = r * (g1[i] + (x - i) * (g1[i + 1] - g1[i]))
                yd1 = w0 * (z1 + f)
                z1 = z1 + dtwaz * (bzym1 - bz * y1 - z1)
                y1 += dt * yd1
                x = (p2 % TWO_PI) * scale
                i = int(x)
                f = r * (g2[i] + (x - i) * (g2[i + 1] - g2[i]))
                yd2 = w0 * (z2 + f)
                z2 = z2 + dtwaz * (bzym2 - bz * y2 - z2)
                y2 += dt * yd2
                x = (p3 % TWO_PI) * scale
                i = int(x)
                f = r * (g3[i] + (x - i) * (g3[i + 1] - g3[i]))
                yd3 = w0 * (z3 + f)
                z3 = z3 + dtwaz * (bzym3 - bz * y3 - z3)
                y3 += dt * yd3
                # PD servo in the actuators: ctrl = (kp y + kd dy/dt) / gear (see models/biped5.xml)
                u_out[0] = ck0 * y0 + cd0 * yd0
                u_out[1] = ck1 * y1 + cd1 * yd1
                u_out[2] = ck2 * y2 + cd2 * yd2
                u_out[3] = ck3 * y3 + cd3 * yd3
            else:
                if t > script_end:
                    self._fall(t, "the first step never landed ahead")
                    break
                target, target_v = script.target(t)
                for i in range(4):
                    u_out[i] = ckl[i] * target[i] + cdl[i] * target_v[i]
            if p_end > 0:
                now = p_start <= t < p_end
                if now != pushing:
                    xfrc[torso, 0] = p_force if now else 0.0
                    pushing = now
            if log_every and k % log_every == 0:
                if cpg_on and not reference:
                    store((p0, p1, p2, p3, w0, w1, w2, w3, pr, wr, r, y0, y1, y2, y3, z0, z1, z2, z3,
                           yd0, yd1, yd2, yd3))
                self._log(t, q, qvel.tolist(), f_l, f_r, p_force if pushing else 0.0)
            mj_step(m, d)
            t = d.time
            z = q[1] + z_off
            if z < fall_h or q[2] > fall_p or q[2] < -fall_p or z != z:
                self._fall(t, "torso too low" if z < fall_h or z != z else "torso pitched over")
                if stop_on_fall:
                    break
            if progress is not None and k % report_every == 0:
                progress(d.time)
            k += 1
            if stop_pr is not None and (ctrl.phi_ref if reference else pr) >= stop_pr:
                break
        if cpg_on and not reference:
            store((p0, p1, p2, p3, w0, w1, w2, w3, pr, wr, r, y0, y1, y2, y3, z0, z1, z2, z3, yd0, yd1, yd2, yd3))
        if pushing:
            xfrc[torso, 0] = 0.0
        if progress is not None:
            progress(d.time)

    def _fall(self, t: float, reason: str) -> None:
        if not self.fell:
            self.fell, self.fall_time, self.fall_reason = True, float(t), reason

    def _log(self, t, q, v, f_l, f_r, push) -> None:
        c = self.ctrl
        if self.cpg_on:
            des, des_v = c.y, c.yd
            phases = c.phi
        else:
            des, des_v = self.script.target(t)
            phases = (math.nan,) * 4
        tau = c.torques(des, des_v, q[3:7], v[3:7])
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
