"""The C kernel of the closed loop (``_cpgloop.c``): its boundary, its loading and one simulation's use of it.

The kernel runs ``WalkSimulation``'s iterations while the CPG is on (see sim/loop.py): the same
floating-point operations in the same order as the readable loop. Parameters and state cross by
ctypes structures that mirror the C ones (``KernelParams``, ``KernelState``); the library's field
layout (``_layout``) and source hash (``kernel_source_hash``) are checked when it is loaded
(``_load_kernel``); ``KERNEL`` is the loaded kernel or None (the pure-Python loop).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import hashlib
import math
import os
import re
import warnings
from pathlib import Path

import mujoco
import numpy as np

from bipedcli.core.dmp import TWO_PI
from bipedcli.infra.errors import BipedError

NJ_MAX, NLEG_MAX = 8, 2  # the C kernel's array sizes (its NJ_MAX, NLEG_MAX)
# MuJoCo's warnings of an unstable simulation (it then resets mjData and carries on)
UNSTABLE_WARNINGS = tuple(int(w) for w in (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
                                           mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADCTRL))
FALL_REASONS = {1: "torso too low", 2: "torso pitched over", 3: "diverged"}


# --------------------------------------------------------------------------- the C structures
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
    ("on_thr", _d), ("off_thr", _d), ("min_air", _d), ("refractory", _d), ("must_lead", _l),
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
        warnings.warn(f"the C kernel {_cpgloop.__file__} disagrees with sim/kernel.py on its structures; "
                      "running the pure-Python loop", RuntimeWarning, stacklevel=2)
        return None
    fn = lib.biped_run
    fn.argtypes = [ctypes.POINTER(KernelParams), ctypes.POINTER(KernelState)]
    fn.restype = ctypes.c_int
    return fn, step


KERNEL = _load_kernel()


# --------------------------------------------------------------------------- one simulation's kernel
class _Kernel:
    """The C kernel for one simulation: its parameters (built once) and a state buffer."""

    def __init__(self, sim):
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

    def begin(self, r) -> None:
        P = self.P
        P.n_steps, (P.push_start, P.push_end, P.push_force) = r.n_steps, r.push
        P.has_stop, P.stop_phase = r.stop_phase is not None, r.stop_phase or 0.0
        P.log_every, P.log, P.log_capacity = r.log_every, r.log.ctypes.data_as(_dp), r.log.shape[0]
        P.warnings_before, P.tick_every = r.warnings_before, r.report_every if r.progress is not None else 0

    def load(self, sim, r) -> None:
        """State into the kernel: the controller's, the detector's and the run's."""
        c, det, S = sim.ctrl, sim.det, self.S
        nj = self.nj
        S.phi[:nj], S.phi_ref, S.omega, S.r = c.phi, c.phi_ref, c.omega_ref, c.r
        S.y[:nj], S.z[:nj], S.yd[:nj], S.t = c.y, c.z, c.yd, sim.d.time
        S.stopping, self.P.r0, self.P.stand[:nj], self.P.ym_per_r[:nj] = c.stopping, c.r0, c.stand, c.ym_per_r
        S.contact[:], S.off_time[:], S.last_time, S.last_leg = det.contact, det.off_time, det.last_time, det.last_leg
        S.pushing, S.k, S.resume, S.n_rows = r.pushing, r.k, r.resume, r.n_rows
        self.P.check_fall = not sim.fell

    def store(self, sim, r) -> None:
        c, det, S = sim.ctrl, sim.det, self.S
        nj = self.nj
        c.phi, c.phi_ref, c.r = S.phi[:nj], S.phi_ref, S.r
        c.y, c.z, c.yd = S.y[:nj], S.z[:nj], S.yd[:nj]
        det.contact, det.off_time = [bool(x) for x in S.contact], S.off_time[:]
        det.last_time, det.last_leg = S.last_time, S.last_leg
        r.pushing, r.k, r.resume, r.n_rows = bool(S.pushing), S.k, bool(S.resume), S.n_rows

    def run(self, sim, r) -> None:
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
