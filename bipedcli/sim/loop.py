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
bit-identical. Parameters and state cross by ctypes structures that mirror the C
ones; the library's field layout and source hash are checked when it is loaded.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import hashlib
import math
import os
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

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
from bipedcli.robot.terrain import Terrain, feature_summary
from bipedcli.settings.config import Config
from bipedcli.sim.detector import Detector, Strike

STATE_SIG = mujoco.mjtState.mjSTATE_INTEGRATION
NJ_MAX, NLEG_MAX = 8, 2  # the C kernel's array sizes (its NJ_MAX, NLEG_MAX)
STEPS = ("c", "python")  # WalkSimulation(step=...): the C kernel or the readable loop
# MuJoCo's warnings of an unstable simulation (it then resets mjData and carries on)
UNSTABLE_WARNINGS = tuple(int(w) for w in (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
                                           mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADCTRL))
FALL_REASONS = {1: "torso too low", 2: "torso pitched over", 3: "diverged"}


def __getattr__(name: str):
    """``LOG_COLUMNS``: the bundled robot's log columns (a simulation's own: ``WalkSimulation.columns``)."""
    if name == "LOG_COLUMNS":
        return list(default_description().log_columns)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# --------------------------------------------------------------------------- the C kernel's boundary
def _mirror(name: str, fields: list) -> type:
    return type(name, (ctypes.Structure,), {"_fields_": fields})


_d, _l, _dp = ctypes.c_double, ctypes.c_long, ctypes.POINTER(ctypes.c_double)
#: the C structures BipedParams and BipedState of _cpgloop.c, field by field (checked by _layout)
KernelParams = _mirror("BipedParams", [
    ("dt", _d), ("kappa", _d), ("k_ref", _d), ("mu", _d), ("r0", _d), ("alpha_z", _d), ("beta_z", _d),
    ("table_scale", _d), ("nj", _l), ("nleg", _l), ("ncol", _l),
    ("coupling", _d * NJ_MAX * NJ_MAX), ("offset", _d * NJ_MAX), ("y_m", _d * NJ_MAX), ("g", _dp * NJ_MAX),
    ("stand", _d * NJ_MAX), ("ym_per_r", _d * NJ_MAX),
    ("ctrl_kp", _d * NJ_MAX), ("ctrl_kd", _d * NJ_MAX), ("kp", _d * NJ_MAX), ("kd", _d * NJ_MAX),
    ("limit", _d * NJ_MAX),
    ("motor", _l), ("sign", _d * NJ_MAX), ("zero", _d * NJ_MAX), ("scale", _d * NJ_MAX), ("ctrl_lo", _d * NJ_MAX),
    ("ctrl_hi", _d * NJ_MAX),
    ("on_thr", _d), ("off_thr", _d), ("min_air", _d), ("refractory", _d), ("must_lead", _l), ("alternate", _l),
    ("z_off", _d), ("fall_h", _d), ("fall_p", _d), ("n_ground", _l), ("ground_x", _dp), ("ground_z", _dp),
    ("qpos_x", _l), ("qpos_z", _l), ("qpos_pitch", _l), ("qpos_joint", _l * NJ_MAX),
    ("qvel_joint", _l * NJ_MAX), ("actuator", _l * NJ_MAX), ("touch", _l * NLEG_MAX), ("foot_site", _l * NLEG_MAX),
    ("nq", _l), ("nv", _l), ("push_body", _l), ("push_axis", _l),
    ("step", ctypes.c_void_p), ("m", ctypes.c_void_p), ("d", ctypes.c_void_p),
    ("qpos", _dp), ("qvel", _dp), ("sensordata", _dp), ("site_xpos", _dp), ("ctrl", _dp),
    ("xfrc_applied", _dp), ("warning_count", ctypes.POINTER(ctypes.c_int) * len(UNSTABLE_WARNINGS)),
    ("n_steps", _l), ("push_start", _d), ("push_end", _d), ("push_force", _d), ("has_stop", _l),
    ("stop_phase", _d), ("log_every", _l), ("log", _dp), ("log_capacity", _l), ("check_fall", _l),
    ("warnings_before", _l), ("tick_every", _l),
])
KernelState = _mirror("BipedState", [
    ("phi", _d * NJ_MAX), ("phi_ref", _d), ("omega", _d), ("r", _d), ("y", _d * NJ_MAX), ("z", _d * NJ_MAX),
    ("yd", _d * NJ_MAX), ("t", _d), ("stopping", _l),
    ("contact", _l * NLEG_MAX), ("off_time", _d * NLEG_MAX), ("last_time", _d), ("last_leg", _l),
    ("pushing", _l), ("k", _l), ("resume", _l), ("n_rows", _l),
    ("n_strikes", _l), ("strike_leg", _l * NLEG_MAX), ("strike_x", _d * NLEG_MAX),
    ("strike_period", _d * NLEG_MAX),
    ("fall", _l),
])
K_DONE, K_STRIKE, K_FALL, K_STOP, K_TICK, K_BAD_CALL = range(6)
#: a stopped robot is at rest when its torso speed stays below REST_SPEED_M_S; judged over the last REST_WINDOW_S
REST_SPEED_M_S, REST_WINDOW_S = 0.02, 2.0
#: `biped walk --stop-at S` (without --duration) walks until S + STOP_SETTLE_S: rest comes about 2 s after S
STOP_SETTLE_S = 6.0
KERNEL_SOURCE = Path(__file__).with_name("_cpgloop.c")
_HASH_LINE = re.compile(rb'#define BIPED_SOURCE_HASH "[0-9a-f]*"')


def kernel_source_hash(source: bytes) -> str:
    """sha256 of _cpgloop.c with its own BIPED_SOURCE_HASH string blanked."""
    return hashlib.sha256(_HASH_LINE.sub(b'#define BIPED_SOURCE_HASH ""', source, count=1)).hexdigest()


def _layout() -> str:
    """The layout string biped_layout() of the C library must return."""
    out = []
    for cls in (KernelParams, KernelState):
        out.append(f"{cls.__name__}:{ctypes.sizeof(cls)};")
        out += [f"{name}:{getattr(cls, name).offset}:{getattr(cls, name).size};" for name, _ in cls._fields_]
    out.append(f"NJ_MAX:{NJ_MAX};NLEG_MAX:{NLEG_MAX};")
    return "".join(out)


def mujoco_library() -> ctypes.CDLL:
    """MuJoCo's C library, the one the mujoco package loaded (any platform's file name)."""
    pkg = Path(mujoco.__file__).parent
    for p in sorted(pkg.iterdir()):
        n = p.name.lower()
        if n.startswith(("libmujoco", "mujoco")) and (n.endswith((".so", ".dylib", ".dll")) or ".so." in n):
            return ctypes.CDLL(str(p))
    found = ctypes.util.find_library("mujoco")
    if found is None:
        raise OSError(f"MuJoCo's C library is not in {pkg} nor on the library path")
    return ctypes.CDLL(found)


def _load_kernel():
    """biped_run of the C kernel (bipedcli/sim/_cpgloop.c) and mj_step's address, or None (pure Python)."""
    if os.environ.get("BIPEDCLI_PURE_PYTHON"):
        return None
    try:
        from bipedcli.sim import _cpgloop  # built by pip install; optional
    except ImportError:
        return None
    try:
        lib = ctypes.CDLL(_cpgloop.__file__)
        for fn, res in ((lib.biped_layout, ctypes.c_char_p), (lib.biped_source_hash, ctypes.c_char_p)):
            fn.restype, fn.argtypes = res, []
        built_hash, layout = lib.biped_source_hash().decode(), lib.biped_layout().decode()
        step = ctypes.cast(mujoco_library().mj_step, ctypes.c_void_p).value
    except (OSError, AttributeError) as exc:
        warnings.warn(f"the C kernel {_cpgloop.__file__} cannot be used ({exc}); rebuild it with "
                      "`pip install -e .`; running the pure-Python loop", RuntimeWarning, stacklevel=2)
        return None
    if KERNEL_SOURCE.is_file() and built_hash != kernel_source_hash(KERNEL_SOURCE.read_bytes()):
        warnings.warn(f"the C kernel {_cpgloop.__file__} was built from another version of {KERNEL_SOURCE.name} "
                      "(stale build); rebuild it with `pip install -e .`; running the pure-Python loop",
                      RuntimeWarning, stacklevel=2)
        return None
    if layout != _layout():
        warnings.warn(f"the C kernel {_cpgloop.__file__} disagrees with sim/loop.py on its structures; "
                      "running the pure-Python loop", RuntimeWarning, stacklevel=2)
        return None
    fn = lib.biped_run
    fn.argtypes = [ctypes.POINTER(KernelParams), ctypes.POINTER(KernelState)]
    fn.restype = ctypes.c_int
    return fn, step


KERNEL = _load_kernel()


def walk_duration(cfg: Config) -> float:
    """sim.duration_s, or with a stop (sim.stop_at_s) at least until STOP_SETTLE_S after it."""
    d = cfg.sim.duration_s
    if cfg.sim.stop_at_s is not None:
        d = max(d, min(3600.0, cfg.sim.stop_at_s + STOP_SETTLE_S))
    return d


def torso_speed(log: np.ndarray, columns=None) -> np.ndarray:
    """The torso's speed (m/s, x and z) at each logged row (``columns``: the log's, default the bundled robot's)."""
    columns = list(columns or default_description().log_columns)
    t = log[:, 0]
    if t.size < 2:
        return np.zeros(t.size)
    vx = np.gradient(log[:, columns.index("torso_x")], t)
    vz = np.gradient(log[:, columns.index("torso_z")], t)
    return np.hypot(vx, vz)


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


class _Kernel:
    """The C kernel for one simulation: its parameters (built once) and a state buffer."""

    def __init__(self, sim: "WalkSimulation"):
        c, bot, d, m, cfg = sim.ctrl, sim.bot, sim.d, sim.m, sim.cfg
        fn, step = sim.kernel
        self.fn = fn
        self.nj = nj = c.nj
        if nj > NJ_MAX or len(bot.desc.legs) != NLEG_MAX:
            raise BipedError(f"the C kernel takes up to {NJ_MAX} joints on {NLEG_MAX} legs; this robot has "
                             f"{nj} on {len(bot.desc.legs)} (run it with step='python')")
        P = self.P = KernelParams()
        P.dt, P.kappa, P.k_ref, P.mu, P.r0 = c.dt, c.kappa, c.k_ref, c.mu, c.r0
        P.alpha_z, P.beta_z, P.table_scale = c.alpha_z, c.beta_z, c.table_n / TWO_PI
        P.nj, P.nleg, P.ncol = nj, len(bot.desc.legs), len(sim.columns)
        for i in range(nj):
            P.coupling[i][:nj] = c.coupling[i]
        P.offset[:nj], P.y_m[:nj] = c.offsets, c.y_m
        self.tables = c.g_arrays  # kept alive: P.g points into them
        P.g[:nj] = [a.ctypes.data_as(_dp) for a in self.tables]
        P.ctrl_kp[:nj], P.ctrl_kd[:nj] = sim.servo_kp, sim.servo_kd
        P.kp[:nj], P.kd[:nj], P.limit[:nj] = c.kp, c.kd, c.limit
        a = bot.act  # torque motors (the PD computed here) or servos; the joints' signs and zeros
        P.motor, P.sign[:nj], P.zero[:nj], P.scale[:nj] = int(bot.motor), a.sign, a.zero, a.scale
        P.ctrl_lo[:nj], P.ctrl_hi[:nj] = a.ctrl_lo, a.ctrl_hi
        hs = cfg.heel_strike
        P.on_thr, P.off_thr, P.min_air, P.refractory = (hs.on_threshold_n, hs.off_threshold_n, hs.min_air_s,
                                                        hs.refractory_s)
        P.must_lead = int(hs.must_lead)
        P.alternate = int(hs.alternate)
        P.z_off, P.fall_h, P.fall_p = sim.z0, cfg.sim.fall_height_m, cfg.sim.fall_pitch_rad
        # the ground's profile (terrain.Terrain.height_at), for the fall check: kept alive here
        self.ground = [np.array(sim.terrain.xs, float), np.array(sim.terrain.zs, float)]
        P.n_ground = len(sim.terrain.xs)
        P.ground_x, P.ground_z = (a.ctypes.data_as(_dp) for a in self.ground)
        P.qpos_x, P.qpos_z, P.qpos_pitch = bot.qpos_x, bot.qpos_z, bot.qpos_pitch
        P.qpos_joint[:nj], P.qvel_joint[:nj], P.actuator[:nj] = bot.joint_qpos, bot.joint_qvel, bot.actuator_ids
        P.touch[:], P.foot_site[:] = bot.touch_adr, bot.foot_site
        P.push_body, P.push_axis = sim.push_body, sim.push_axis
        P.nq, P.nv = m.nq, m.nv
        P.step, P.m, P.d = step, m._address, d._address
        P.qpos, P.qvel, P.sensordata = (d.qpos.ctypes.data_as(_dp), d.qvel.ctypes.data_as(_dp),
                                        d.sensordata.ctypes.data_as(_dp))
        P.site_xpos, P.ctrl = d.site_xpos.ctypes.data_as(_dp), d.ctrl.ctypes.data_as(_dp)
        P.xfrc_applied = d.xfrc_applied.ctypes.data_as(_dp)
        # d.warning[w].number for each w: a strided view into mjData's array of mjWarningStat
        number = d.warning.number
        P.warning_count[:] = [ctypes.cast(number.ctypes.data + w * number.strides[0], ctypes.POINTER(ctypes.c_int))
                              for w in UNSTABLE_WARNINGS]
        self.S = KernelState()
        self.P_ref, self.S_ref = ctypes.byref(P), ctypes.byref(self.S)

    def begin(self, r: _Run) -> None:
        P = self.P
        P.n_steps, (P.push_start, P.push_end, P.push_force) = r.n_steps, r.push
        P.has_stop, P.stop_phase = r.stop_phase is not None, r.stop_phase or 0.0
        P.log_every, P.log, P.log_capacity = r.log_every, r.log.ctypes.data_as(_dp), r.log.shape[0]
        P.warnings_before, P.tick_every = r.warnings_before, r.report_every if r.progress is not None else 0

    def load(self, sim: "WalkSimulation", r: _Run) -> None:
        """State into the kernel: the controller's, the detector's and the run's."""
        c, det, S = sim.ctrl, sim.det, self.S
        nj = self.nj
        S.phi[:nj], S.phi_ref, S.omega, S.r = c.phi, c.phi_ref, c.omega_ref, c.r
        S.y[:nj], S.z[:nj], S.yd[:nj], S.t = c.y, c.z, c.yd, sim.d.time
        S.stopping, self.P.r0, self.P.stand[:nj], self.P.ym_per_r[:nj] = c.stopping, c.r0, c.stand, c.ym_per_r
        S.contact[:], S.off_time[:], S.last_time, S.last_leg = det.contact, det.off_time, det.last_time, det.last_leg
        S.pushing, S.k, S.resume, S.n_rows = r.pushing, r.k, r.resume, r.n_rows
        self.P.check_fall = not sim.fell

    def store(self, sim: "WalkSimulation", r: _Run) -> None:
        c, det, S = sim.ctrl, sim.det, self.S
        nj = self.nj
        c.phi, c.phi_ref, c.r = S.phi[:nj], S.phi_ref, S.r
        c.y, c.z, c.yd = S.y[:nj], S.z[:nj], S.yd[:nj]
        det.contact, det.off_time = [bool(x) for x in S.contact], S.off_time[:]
        det.last_time, det.last_leg = S.last_time, S.last_leg
        r.pushing, r.k, r.resume, r.n_rows = bool(S.pushing), S.k, bool(S.resume), S.n_rows

    def run(self, sim: "WalkSimulation", r: _Run) -> None:
        """Iterations in C until the run ends or the CPG would need Python."""
        S = self.S
        self.begin(r)
        while True:
            self.load(sim, r)
            code = self.fn(self.P_ref, self.S_ref)
            self.store(sim, r)
            if code == K_STRIKE:
                for i in range(S.n_strikes):
                    period = S.strike_period[i]
                    sim._on_strike(S.strike_leg[i], S.t, S.strike_x[i], None if math.isnan(period) else period)
            elif code == K_FALL:
                sim._fall(S.t, FALL_REASONS[S.fall])
                if r.stop_on_fall or (r.stop_phase is not None and sim.ctrl.phi_ref >= r.stop_phase):
                    r.stopped = True
                    return
            elif code == K_TICK:
                r.progress(sim.d.time)
            elif code == K_STOP:
                r.stopped = True
                return
            elif code == K_DONE:
                return
            else:
                raise RuntimeError(f"the C kernel refused the call (code {code})")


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
        self.handover_phase = math.pi + cfg.cpg.reset_offset_rad
        self._played = played_start(self.bot, self.desc, cfg, traj := self.ctrl.desired_at)  # (None, 0) for a script
        self.script = FirstStep(cfg.first_step, traj(self.handover_phase), self.desc, traj, cfg.cpg.reset_offset_rad, self._played[0])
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
        self.cpg_on = False
        self.t_cpg = None
        self.x_cpg = None
        self.det = Detector(cfg.heel_strike)
        self.strikes: list[Strike] = []
        self.fell = False
        self.fall_time = None
        self.fall_reason = ""
        self.push = (0.0, 0.0, 0.0)  # start, end, force (N, +x forward)
        self._log_blocks: list[np.ndarray] = []  # the logged rows, one array per run() call
        self._kernel: _Kernel | None = None
        self._warning_number = self.d.warning.number  # a view into mjData
        # stopping (sim.stop_at_s): requested at that time, begun by the CPG at the next heel strike
        self.stop_at = cfg.sim.stop_at_s
        self.stop_requested = False
        self.stop_strike: Strike | None = None  # the heel strike at which the CPG began to stop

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
        self.d.xfrc_applied[:] = 0.0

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
        if self.stop_requested and not ctrl.stopping:
            ctrl.begin_stop(self.standing_posture(leg))
            self.stop_strike = self.strikes[-1]
        return True

    def standing_posture(self, front: int) -> list[float]:
        """Where a stop ends: double support, the hips split by +-STOP_HIP_SPLIT_RAD about their
        offset with the ``front`` leg (0 left, 1 right, the one that just struck) ahead, the knees at theirs."""
        return self.ctrl.standing_posture(front)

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
        qpos, qvel, sens, site_xpos = d.qpos, d.qvel, d.sensordata, d.site_xpos
        ta, tb = bot.touch_adr
        script_end = self.script.end_s + self.cfg.first_step.timeout_s

        def foot_x(leg: int) -> float:
            return float(site_xpos[bot.foot_site[leg], 0])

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
            self._servo(target, target_v)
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
                d.xfrc_applied[self.push_body, self.push_axis] = force
            m.opt.timestep = frac
            mujoco.mj_step(m, d)
        finally:
            m.opt.timestep = dt0
            c.dt = cdt0
            d.xfrc_applied[self.push_body, self.push_axis] = 0.0
        if abs(d.time - t - frac) > 1e-12 or abs(c.phi_ref - pr0 - frac * c.omega_ref) > 1e-9:
            raise BipedError("internal: a shortened step did not advance the simulation as expected")

    def _servo(self, target, target_v) -> None:
        """The servo references: ctrl = (kp y + kd dy/dt) / gear; the actuators close the PD loop. Torque motors:
        the PD here, ctrl = sign tau / gear clipped to the ctrlrange (robot/actuation.motor_ctrl)."""
        u = self.d.ctrl
        if self.motor:
            q, v, c, act = self.d.qpos, self.d.qvel, self.ctrl, self.bot.act
            for i, a in enumerate(self.bot.actuator_ids):
                s, z, qa, va = self._frames[i]
                u[a] = motor_ctrl(c.kp[i], c.kd[i], s, z, act.scale[i], act.ctrl_lo[i], act.ctrl_hi[i],
                                  target[i], target_v[i], float(q[qa]), float(v[va]))
            return
        for i, a in enumerate(self.bot.actuator_ids):
            u[a] = self.servo_kp[i] * target[i] + self.servo_kd[i] * target_v[i]

    def _push_edge(self, r: _Run, t: float) -> None:
        p_start, p_end, p_force = r.push
        if p_end > 0:
            now = p_start <= t < p_end
            if now != r.pushing:
                self.d.xfrc_applied[self.push_body, self.push_axis] = p_force if now else 0.0
                r.pushing = now

    def _fall_reason(self, q: list, v: list, warnings_before: int) -> str:
        """After mj_step, on the new state q, v: 'diverged' (MuJoCo's instability warnings, a
        non-finite state), else a fall of the pose (torso low above the ground under it, or pitched over);
        '' if none."""
        bot, isfinite = self.bot, math.isfinite
        if self._warnings() != warnings_before or not (all(map(isfinite, q)) and all(map(isfinite, v))):
            return "diverged"
        z = q[bot.qpos_z] + self.z0
        if self.terrain.xs:  # the torso's height above the ground under it
            z -= self.terrain.height_at(q[bot.qpos_x])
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

    def terrain_summary(self) -> dict:
        """The terrain and where the robot got to relative to its feature (terrain.feature_summary)."""

        return feature_summary(self.cfg, self.strikes, float(self.d.qpos[self.bot.qpos_x]))

    def stop_summary(self) -> dict:
        """How a stop (sim.stop_at_s) went, from the logged rows: ``stopped`` (not fallen, torso speed below
        REST_SPEED_M_S over the last REST_WINDOW_S), the stopping time (from stop_at_s until the speed stays
        below REST_SPEED_M_S) and distance (torso x then minus at stop_at_s); {} without a stop."""
        if self.stop_at is None:
            return {}
        log = self.log_array()
        out = {"stop_at_s": self.stop_at, "stop_strike_s": self.stop_strike.time_s if self.stop_strike else None,
               "stop_strike_leg": self.stop_strike.leg if self.stop_strike else None, "stopped": False,
               "stopping_time_s": None, "stopping_distance_m": None, "final_speed_m_s": None}
        if log.shape[0] < 2 or self.time <= self.stop_at:
            return out
        t, x = log[:, 0], log[:, self.columns.index("torso_x")]
        speed = torso_speed(log, self.columns)
        last = t >= t[-1] - REST_WINDOW_S
        out["final_speed_m_s"] = float(speed[last].max())
        out["stopped"] = bool(not self.fell and self.stop_strike is not None and t[-1] - self.stop_at >= REST_WINDOW_S
                              and out["final_speed_m_s"] < REST_SPEED_M_S)
        if out["stopped"]:
            moving = np.flatnonzero((speed >= REST_SPEED_M_S) & (t >= self.stop_at))
            i = moving[-1] + 1 if moving.size else int(np.searchsorted(t, self.stop_at))
            out["stopping_time_s"] = float(t[i] - self.stop_at)
            out["stopping_distance_m"] = float(x[i] - np.interp(self.stop_at, t, x))
        return out

    def forward_speed(self) -> float:
        if self.t_cpg is None or self.time <= self.t_cpg:
            return 0.0
        return (float(self.d.qpos[self.bot.qpos_x]) - self.x_cpg) / (self.time - self.t_cpg)
