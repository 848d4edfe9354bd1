"""The closed loop: MuJoCo physics + first step + CPG controller + heel-strike detection.

``WalkSimulation`` can be advanced piecewise, snapshotted (physics state with
``mjSTATE_INTEGRATION``, bit-exact, plus the controller's and detector's state) and
restored, so that perturbation trials fork from one steady gait.

One iteration of the loop (``run``): heel-strike detection (``Detector.update``; a
strike applies eq 17-19 through ``CPGController.heel_strike``), the CPG update
(``CPGController.step``) or the first step's script, the servo references
(``_servo``), push edges, a logged row (``_log``), ``mj_step``, the fall check
(``_fall_reason``) and the stop phase. Two implementations of it:

* the readable one, ``_run_python``, built from those methods: ``WalkSimulation(step="python")``,
  the default where the C kernel is not built (or ``BIPEDCLI_PURE_PYTHON=1``), and the test oracle;
* the fast one, the C kernel ``_cpgloop.c``, for every iteration while the CPG is on
  (the first step, about 1.5 s, stays in Python); it returns to Python at a confirmed
  heel strike, a fall, a stop, a progress tick and at the end.

Both do the same floating-point operations in the same order: a test finds them
bit-identical. The kernel's boundary (its ctypes structures, the library's loading and
checks) is sim/kernel.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from bipedcli.core.controller import CPGController
from bipedcli.core.dmp import TWO_PI
from bipedcli.core.first_step import FirstStep, played_start
from bipedcli.core.phase_reset import RIGHT, reset_phase
from bipedcli.core.weights import WeightFile
from bipedcli.infra.errors import BipedError
from bipedcli.robot.description import default_description
from bipedcli.robot.actuation import motor_ctrl
from bipedcli.robot.limits import range_excess
from bipedcli.robot.model import Biped, build_model
from bipedcli.robot.physics import Physics
from bipedcli.robot.terrain import Terrain, TerrainSummary
from bipedcli.sim.crossing import judge
from bipedcli.settings.config import Config
from bipedcli.sim.detector import Detector, Strike
from bipedcli.sim.kernel import KERNEL, UNSTABLE_WARNINGS, _Kernel
from bipedcli.sim.records import NO_PUSH, Push, StopSummary
from bipedcli.sim.stop import STOP_SETTLE_S, Stop

STATE_SIG = mujoco.mjtState.mjSTATE_INTEGRATION
STEPS = ("c", "python")  # WalkSimulation(step=...): the C kernel or the readable loop


def __getattr__(name: str):
    """``LOG_COLUMNS``: the bundled robot's log columns (a simulation's own: ``WalkSimulation.columns``)."""
    if name == "LOG_COLUMNS":
        return list(default_description().log_columns)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def walk_duration(cfg: Config) -> float:
    """sim.duration_s, or with a stop (sim.stop_at_s) at least until STOP_SETTLE_S after it."""
    d = cfg.sim.duration_s
    if cfg.sim.stop_at_s is not None:
        d = max(d, min(3600.0, cfg.sim.stop_at_s + STOP_SETTLE_S))
    return d


# --------------------------------------------------------------------------- events (sim/detector.py)

@dataclass
class _Run:
    """One run() call: its settings and where it is."""

    n_steps: int
    log_every: int
    log: np.ndarray
    stop_phase: float | None
    stop_on_fall: bool
    progress: object
    report_every: int
    push: tuple
    warnings_before: int
    k: int = 0
    n_rows: int = 0
    pushing: bool = False
    resume: bool = False  # the detector has run for iteration k (the kernel returned a heel strike)
    stopped: bool = False



def first_step_gains(fs, kinds, ctrl) -> tuple[list[float], list[float]] | None:
    """Torque motors: the ankles' PD during the first step (first_step.kp_ankle / kd_ankle), the others the
    controller's; None where neither is set (the controller's gains throughout)."""
    if fs.kp_ankle is None and fs.kd_ankle is None:
        return None
    kp = [fs.kp_ankle if (k == "ankle" and fs.kp_ankle is not None) else g for g, k in zip(ctrl.kp, kinds)]
    kd = [fs.kd_ankle if (k == "ankle" and fs.kd_ankle is not None) else g for g, k in zip(ctrl.kd, kinds)]
    return kp, kd


# --------------------------------------------------------------------------- the simulation
class WalkSimulation:
    """The closed loop of one robot (``bot.desc``: its joints, legs and log ``columns``).

    ``step``: "c" (the C kernel while the CPG is on; the default where it is built) or "python" (the
    readable loop; the default without the kernel or with BIPEDCLI_PURE_PYTHON=1). ``step_impl``
    can be switched between runs.
    """

    def __init__(self, cfg: Config, weights: WeightFile, seed: int | None = None, step: str | None = None):
        self.cfg = cfg
        # sim.timestep_s null: the model's own step (its integrator is always the model's)
        self.bot = Biped(build_model(cfg.robot, cfg.sim.timestep_s, cfg.pd, terrain=cfg.terrain))
        self.desc = self.bot.desc
        self.columns = list(self.desc.log_columns)
        self.step_impl = step or ("c" if KERNEL is not None else "python")
        self.terrain = Terrain.of(cfg.terrain)
        self.m, self.d = self.bot.model, self.bot.data
        self.dt = float(self.m.opt.timestep)
        # the PD gains: a servo's as the model's actuators apply them; torque motors: pd.* by kind (robot/actuation.py)
        self.motor = self.bot.motor
        gains = self.desc.gains(cfg.pd) if self.motor else (self.bot.joint_kp, self.bot.joint_kd)
        self.ctrl = CPGController(cfg, weights, self.bot.torque_limit, self.dt, layout=self.desc, gains=gains)
        self._script_gains = first_step_gains(cfg.first_step, self.desc.kinds, self.ctrl) if self.motor else None
        self.handover_phase = math.pi + cfg.cpg.reset_offset_rad
        self._played = played_start(self.bot, self.desc, cfg, traj := self.ctrl.desired_at)  # (None, 0) for a script
        self.script = FirstStep(cfg.first_step, traj(self.handover_phase), self.desc, traj, cfg.cpg.reset_offset_rad, self._played[0])
        # first_step.ankle_gains_until: the first step's ankle gains through the settle only, or until the CPG starts
        self._script_gains_end = float(self.script.times[1]) if cfg.first_step.ankle_gains_until == "shift" else math.inf
        self.push_body, self.push_axis = self.bot.torso_body, 0  # the push: a force along x on the torso
        # the PD servo in the actuators: ctrl = (kp y + kd dy/dt) / gear (see models/biped5.xml); motors: _servo
        self.servo_kp = [float(x) for x in self.bot.ctrl_kp] if not self.motor else [0.0] * self.ctrl.nj
        self.servo_kd = [float(x) for x in self.bot.ctrl_kd] if not self.motor else [0.0] * self.ctrl.nj
        self._frames = list(zip(self.bot.act.sign, self.bot.act.zero, self.bot.joint_qpos, self.bot.joint_qvel))
        seed = cfg.seed if seed is None else seed
        posture = list(self.script.initial)
        if seed:
            rng = np.random.default_rng(seed)
            posture = (np.array(posture) + cfg.sim.init_noise_rad * rng.standard_normal(len(posture))).tolist()
            posture = [max(q, 0.0) if k == "knee" else q for q, k in zip(posture, self.desc.kinds)]
        played = self._played[0] is not None  # first_step.mode trajectory: the gait's own lean, else the config's
        self.bot.set_posture(*posture, pitch=self._played[1] if played else cfg.first_step.torso_pitch_rad)
        self.limit_warnings = self._limit_warnings()
        self.z0 = float(self.m.body_pos[self.bot.torso_body][2]) - self.bot.zero_root_z  # rootz's ref (Walker2d's)
        self.physics = Physics(self.bot, self.z0)  # the robot's state by name (robot/physics.py)
        self.cpg_on = False
        self.t_cpg = None
        self.x_cpg = None
        self.det = Detector(cfg.heel_strike)
        self.strikes: list[Strike] = []
        self.fell = False
        self.fall_time = None
        self.fall_reason = ""
        self.push: Push = NO_PUSH  # start, end, force (N, +x forward)
        self._log_blocks: list[np.ndarray] = []  # the logged rows, one array per run() call
        self._kernel: _Kernel | None = None
        self._warning_number = self.d.warning.number  # a view into mjData
        # stopping (sim.stop_at_s): requested at that time, begun by the CPG at the next heel strike
        self.stop_at = cfg.sim.stop_at_s
        self.stop_requested = False
        self.stop = Stop(self.stop_at) if self.stop_at is not None else None  # its hooks: sim/stop.py
        self.task = None  # the task being run (sim/task.run_task): its on_strike hook is called at each strike
        self._check_start()

    def _check_start(self) -> None:
        """A robot that stands fallen in its initial posture (sim.fall_height_m above a torso that stands lower,
        a first-step pitch beyond sim.fall_pitch_rad) would "fall" at its first step: one line naming the value."""
        q, s = list(self.d.qpos), self.cfg.sim
        why = self._fall_reason(q, list(self.d.qvel), self._warnings())
        if why == "torso too low":
            z = self._torso_height(q)
            raise BipedError(f"the robot stands with its torso at {z:.3g} m in its initial posture, below "
                             f"sim.fall_height_m {s.fall_height_m:g}: every walk would be a fall at once (set "
                             f"sim.fall_height_m below the standing height)")
        if why == "torso pitched over":
            raise BipedError(f"the initial posture's torso pitch {q[self.bot.qpos_pitch]:+.3g} rad is beyond "
                             f"sim.fall_pitch_rad {s.fall_pitch_rad:g}: every walk would be a fall at once")

    def _limit_warnings(self) -> list[str]:
        """The CPG's limit cycle (y_m + r0 Y(phi)) and the first step against the model's joint ranges."""
        c = self.ctrl
        cyc = np.array([[c.y_m[i] + c.r0 * c.tables.y[k].min(), c.y_m[i] + c.r0 * c.tables.y[k].max()]
                        for i, k in enumerate(c.kinds)])
        keys = self.script.keys
        first = np.stack([keys.min(axis=0), keys.max(axis=0)], axis=1)
        return (range_excess(self.m, self.bot, cyc, "the learned trajectory")
                + range_excess(self.m, self.bot, first, "the first step"))

    @property
    def step_impl(self) -> str:
        """"c" or "python": the implementation of the loop's iterations while the CPG is on."""
        return self._step_impl

    @step_impl.setter
    def step_impl(self, step: str) -> None:
        if step not in STEPS:
            raise ValueError(f"step must be one of {STEPS}, not {step!r}")
        if step == "c" and KERNEL is None:
            raise BipedError("the C kernel is not built (or BIPEDCLI_PURE_PYTHON is set): run with step='python'")
        self._step_impl = step
        self.kernel = KERNEL if step == "c" else None
        self._kernel = None

    @property
    def time(self) -> float:
        return float(self.d.time)

    # ------------------------------------------------------------------ snapshot / fork
    def snapshot(self) -> dict:
        size = mujoco.mj_stateSize(self.m, STATE_SIG)
        buf = np.empty(size)
        mujoco.mj_getState(self.m, self.d, buf, STATE_SIG)
        return {"physics": buf, "ctrl": self.ctrl.get_state(), "cpg_on": self.cpg_on, "t_cpg": self.t_cpg,
                "x_cpg": self.x_cpg, "det": self.det.get_state(), "n_strikes": len(self.strikes)}

    def restore(self, snap: dict) -> None:
        mujoco.mj_setState(self.m, self.d, snap["physics"], STATE_SIG)
        mujoco.mj_forward(self.m, self.d)
        self.ctrl.set_state(snap["ctrl"])
        self.cpg_on, self.t_cpg, self.x_cpg = snap["cpg_on"], snap["t_cpg"], snap["x_cpg"]
        self.det.set_state(snap["det"])
        del self.strikes[snap["n_strikes"]:]
        self.fell, self.fall_time, self.fall_reason = False, None, ""
        self.physics.clear_forces()

    # ------------------------------------------------------------------ events
    def _on_strike(self, leg: int, t: float, x: float, period: float | None) -> bool:
        """A confirmed heel strike: the CPG starts (first right strike after the lift) or eq 17-19 act."""
        ctrl = self.ctrl
        phi_before = ctrl.phi_ref
        if not self.cpg_on:
            if leg != RIGHT or t < self.script.lift_s:
                return False
            self.cpg_on, self.t_cpg, self.x_cpg = True, t, x
            ctrl.start(reset_phase(RIGHT, self.cfg.cpg.reset_offset_rad))
            phi_before, period = math.nan, None
        else:
            ctrl.heel_strike(leg, period)
        self.strikes.append(Strike(t, "L" if leg == 0 else "R", period, ctrl.omega_ref, phi_before, x))
        if self.stop is not None:
            self.stop.on_strike(self, self.strikes[-1])
        if self.task is not None:
            self.task.on_strike(self, self.strikes[-1])
        return True

    @property
    def stop_strike(self) -> Strike | None:
        """The heel strike at which the CPG began to stop (sim.stop_at_s), or None."""
        return self.stop.strike if self.stop is not None else None

    def _fall(self, t: float, reason: str) -> None:
        if not self.fell:
            self.fell, self.fall_time, self.fall_reason = True, float(t), reason

    def _warnings(self) -> int:
        """How many times MuJoCo has warned of an unstable simulation (it then resets mjData)."""
        n = self._warning_number.tolist()
        return sum(n[w] for w in UNSTABLE_WARNINGS)

    # ------------------------------------------------------------------ the loop
    def run(self, duration: float, log_every: int | None = None, stop_on_fall: bool = True,
            progress=None, stop_at_phase: float | None = None) -> None:
        """Advance ``duration`` seconds (or until a fall); log a row every ``log_every`` steps.

        ``stop_at_phase``: stop as soon as phi_ref reaches this phase (mod 2 pi, the next time).
        """
        n_steps = int(round(duration / self.dt))
        stop = None
        if stop_at_phase is not None:
            pr = self.ctrl.phi_ref
            stop = pr + (stop_at_phase - pr) % TWO_PI
            if stop - pr < 1e-9:
                stop += TWO_PI
        every = log_every or 0
        log = np.empty(((n_steps + every - 1) // every if every else 0, len(self.columns)))
        r = _Run(n_steps, every, log, stop, stop_on_fall, progress, max(1, n_steps // 200), self.push,
                 self._warnings())
        # a stop requested (sim.stop_at_s) within this call: the iterations before it, then the rest
        ends = [n_steps]
        if self.stop_at is not None and not self.stop_requested:
            k_stop = int(round((self.stop_at - self.d.time) / self.dt))
            if k_stop <= 0:
                self.stop_requested = True
            elif k_stop < n_steps:
                ends.insert(0, k_stop)
        for end in ends:
            r.n_steps = end
            while r.k < end and not r.stopped:
                if self.kernel is not None and self.cpg_on:
                    if self._kernel is None:
                        self._kernel = _Kernel(self)
                    self._kernel.run(self, r)
                else:
                    self._run_python(r, hand_over=self.kernel is not None)
            if r.k >= end and end < n_steps:
                self.stop_requested = True
        if r.pushing:
            self.d.xfrc_applied[self.push_body, self.push_axis] = 0.0
        self._log_blocks.append(log[:r.n_rows])
        if progress is not None:
            progress(self.d.time)

    def _run_python(self, r: _Run, hand_over: bool) -> None:
        """The readable loop (until the run ends; with ``hand_over``, until the CPG is on)."""
        m, d, ctrl, det, bot = self.m, self.d, self.ctrl, self.det, self.bot
        qpos, qvel, sens = d.qpos, d.qvel, d.sensordata
        ta, tb = bot.touch_adr
        script_end = self.script.end_s + self.cfg.first_step.timeout_s

        foot_x = self.physics.foot_x
        q, v = qpos.tolist(), qvel.tolist()
        while r.k < r.n_steps:
            t = d.time
            force = (float(sens[ta]), float(sens[tb]))
            if not r.resume:
                det.update(t, force, foot_x, self._on_strike)
            r.resume = False
            if self.cpg_on:
                ctrl.step()
                target, target_v = ctrl.y, ctrl.yd
            else:
                if t > script_end:
                    self._fall(t, "the first step never landed ahead")
                    r.stopped = True
                    return
                target, target_v = self.script.target(t)
            self._servo(target, target_v, self._script_gains if t < self._script_gains_end else None)
            self._push_edge(r, t)
            if r.log_every and r.k % r.log_every == 0:
                self._log(r, t, q, v, force, target, target_v)
            mujoco.mj_step(m, d)
            r.k += 1
            q, v = qpos.tolist(), qvel.tolist()
            if not self.fell:
                reason = self._fall_reason(q, v, r.warnings_before)
                if reason:
                    self._fall(d.time, reason)
                    if r.stop_on_fall:
                        r.stopped = True
                        return
            if r.progress is not None and (r.k - 1) % r.report_every == 0:
                r.progress(d.time)
            if r.stop_phase is not None and ctrl.phi_ref >= r.stop_phase:
                r.stopped = True
                return
            if hand_over and self.cpg_on:
                return

    def partial_step(self, frac: float) -> None:
        """One iteration of the loop shortened to ``frac`` s: the CPG (CPGController.step), the servo
        references, the push and mj_step, with the model's and the controller's step set to ``frac`` for it.
        No heel-strike detection, log row or fall check (the stride map's alignment: the foot is still in
        the air, see experiments/stability/walker.py)."""
        m, d, c = self.m, self.d, self.ctrl
        t = float(d.time)
        p0, p1, force = self.push
        dt0, cdt0 = m.opt.timestep, c.dt
        pr0 = c.phi_ref
        try:
            c.dt = frac
            c.step()
            self._servo(c.y, c.yd)
            if p1 > 0 and p0 <= t < p1:
                self.physics.set_torso_force(force)
            m.opt.timestep = frac
            mujoco.mj_step(m, d)
        finally:
            m.opt.timestep = dt0
            c.dt = cdt0
            self.physics.set_torso_force(0.0)
        if abs(d.time - t - frac) > 1e-12 or abs(c.phi_ref - pr0 - frac * c.omega_ref) > 1e-9:
            raise BipedError("internal: a shortened step did not advance the simulation as expected")

    def _servo(self, target, target_v, gains=None) -> None:
        """The servo references: ctrl = (kp y + kd dy/dt) / gear; the actuators close the PD loop. Torque motors:
        the PD here, ctrl = sign tau / gear clipped to the ctrlrange (robot/actuation.motor_ctrl), with ``gains``
        (kp, kd) or the controller's."""
        u = self.d.ctrl
        if self.motor:
            q, v, c, act = self.d.qpos, self.d.qvel, self.ctrl, self.bot.act
            kp, kd = gains or (c.kp, c.kd)
            for i, a in enumerate(self.bot.actuator_ids):
                s, z, qa, va = self._frames[i]
                u[a] = motor_ctrl(kp[i], kd[i], s, z, act.scale[i], act.ctrl_lo[i], act.ctrl_hi[i],
                                  target[i], target_v[i], float(q[qa]), float(v[va]))
            return
        for i, a in enumerate(self.bot.actuator_ids):
            u[a] = self.servo_kp[i] * target[i] + self.servo_kd[i] * target_v[i]

    def _push_edge(self, r: _Run, t: float) -> None:
        p_start, p_end, p_force = r.push
        if p_end > 0:
            now = p_start <= t < p_end
            if now != r.pushing:
                self.physics.set_torso_force(p_force if now else 0.0)
                r.pushing = now

    def _torso_height(self, q: list) -> float:
        """The torso's height above the ground under it (the fall check's)."""
        z = q[self.bot.qpos_z] + self.z0
        if self.terrain.xs:
            z -= self.terrain.height_at(q[self.bot.qpos_x])
        return z

    def _fall_reason(self, q: list, v: list, warnings_before: int) -> str:
        """After mj_step, on the new state q, v: 'diverged' (MuJoCo's instability warnings, a
        non-finite state), else a fall of the pose (torso low above the ground under it, or pitched over);
        '' if none."""
        bot, isfinite = self.bot, math.isfinite
        if self._warnings() != warnings_before or not (all(map(isfinite, q)) and all(map(isfinite, v))):
            return "diverged"
        z = self._torso_height(q)
        pitch = q[bot.qpos_pitch]
        fall_p = self.cfg.sim.fall_pitch_rad
        if z < self.cfg.sim.fall_height_m or z != z:
            return "torso too low"
        if pitch > fall_p or pitch < -fall_p:
            return "torso pitched over"
        return ""

    def _log(self, r: _Run, t: float, q: list, v: list, force: tuple, target, target_v) -> None:
        c, bot = self.ctrl, self.bot
        if self.cpg_on:
            phi_ref, phases = c.phi_ref, c.phi
        else:
            phi_ref, phases = math.nan, (math.nan,) * c.nj
        qj = [s * (q[qa] - z) for s, z, qa, _ in self._frames]  # the paper's convention (robot/actuation.py)
        if self.motor:  # the torque sent, at the joint in the paper's convention
            tau = [s * self.d.ctrl[a] * sc for (s, *_), a, sc in zip(self._frames, bot.actuator_ids, bot.act.scale)]
        else:
            tau = c.torques(target, target_v, qj, [s * v[va] for s, _, _, va in self._frames])
        push = r.push[2] if r.pushing else 0.0
        r.log[r.n_rows] = (t, self.cpg_on, phi_ref, c.omega_ref, *phases, *target, *qj, *tau, *force,
                           *self.det.contact, q[bot.qpos_x], q[bot.qpos_z] + self.z0,
                           q[bot.qpos_pitch], push)
        r.n_rows += 1

    # ------------------------------------------------------------------ results
    def log_array(self) -> np.ndarray:
        if not self._log_blocks:
            return np.empty((0, len(self.columns)))
        return np.concatenate(self._log_blocks)

    def step_periods(self) -> np.ndarray:
        return np.array([s.step_period_s for s in self.strikes if s.step_period_s is not None])

    def terrain_record(self) -> TerrainSummary:
        """The terrain and where the robot got to relative to its feature (robot/terrain.TerrainSummary)."""
        return judge(self)

    def terrain_summary(self) -> dict:
        """summary.json's terrain keys (``terrain_record``)."""
        return self.terrain_record().to_dict()

    def stop_record(self) -> StopSummary | None:
        """How a stop (sim.stop_at_s) went (``sim/stop.Stop.result``); None without a stop."""
        return self.stop.result(self) if self.stop is not None else None

    def stop_summary(self) -> dict:
        """summary.json's stop keys (``stop_record``); {} without a stop."""
        rec = self.stop_record()
        return rec.to_dict() if rec is not None else {}

    def forward_speed(self) -> float:
        if self.t_cpg is None or self.time <= self.t_cpg:
            return 0.0
        return (self.physics.torso_x - self.x_cpg) / (self.time - self.t_cpg)
