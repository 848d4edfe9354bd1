"""The C kernel of the closed loop (``_cpgloop.c``): its boundary, its loading and one simulation's use of it.

The kernel runs ``WalkSimulation``'s iterations while the CPG is on (see sim/loop.py): the same
floating-point operations in the same order as the readable loop. Its boundary is ctypes structures
that mirror the C ones: ``KernelParams`` (built once per simulation; per run() call only that call's
settings), the controller's and the detector's own state buffers (``CPGController.state``,
``Detector.state``: the kernel reads and writes them in place through pointers, nothing is copied)
and ``KernelState`` (the call's counters: time, step, rows, and what a return reports). The
library's field layout (``_layout``) and source hash (``kernel_source_hash``) are checked when it is
loaded (``_load_kernel``); ``KERNEL`` is the loaded kernel or None (the pure-Python loop).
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

from bipedcli.core.controller import NJ_MAX, state_type
from bipedcli.core.dmp import TWO_PI
from bipedcli.infra.errors import BipedError
from bipedcli.sim.detector import DetectorState

NLEG_MAX = 2  # the C kernel's legs (its NLEG_MAX; its NJ_MAX is core.controller's)
# MuJoCo's warnings of an unstable simulation (it then resets mjData and carries on)
UNSTABLE_WARNINGS = tuple(int(w) for w in (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
                                           mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADCTRL))
FALL_REASONS = {1: "torso too low", 2: "torso pitched over", 3: "diverged"}


# --------------------------------------------------------------------------- the C structures
def _mirror(name: str, fields: list) -> type:
    return type(name, (ctypes.Structure,), {"_fields_": fields})


_d, _l, _dp = ctypes.c_double, ctypes.c_long, ctypes.POINTER(ctypes.c_double)
#: the C structures BipedParams and BipedState of _cpgloop.c, field by field (checked by _layout, with the
#: state buffers CpgState = core.controller.state_type(NJ_MAX) and DetectorState = sim.detector.DetectorState)
KernelParams = _mirror("BipedParams", [
    ("dt", _d), ("kappa", _d), ("k_ref", _d), ("mu", _d), ("alpha_z", _d), ("beta_z", _d),
    ("table_scale", _d), ("nj", _l), ("nleg", _l), ("ncol", _l),
    ("coupling", _d * NJ_MAX * NJ_MAX), ("offset", _d * NJ_MAX), ("y_m", _d * NJ_MAX), ("g", _dp * NJ_MAX),
    ("cpg", ctypes.c_void_p), ("det", ctypes.c_void_p),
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
    ("stop_phase", _d), ("log_every", _l), ("log", ctypes.c_void_p), ("log_capacity", _l), ("check_fall", _l),
    ("warnings_before", _l), ("tick_every", _l),
])
KernelState = _mirror("BipedState", [
    ("t", _d), ("pushing", _l), ("k", _l), ("resume", _l), ("n_rows", _l),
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
    for cls in (KernelParams, KernelState, state_type(NJ_MAX), DetectorState):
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
    """The C kernel for one simulation: its parameters (built once), pointing at the controller's and the
    detector's state buffers, and the call's counters (``S``)."""

    def __init__(self, sim):
        c, bot, d, m, cfg = sim.ctrl, sim.bot, sim.d, sim.m, sim.cfg
        fn, step = sim.kernel
        self.fn = fn
        self.nj = nj = c.nj
        if nj > NJ_MAX or len(bot.desc.legs) != NLEG_MAX:
            raise BipedError(f"the C kernel takes up to {NJ_MAX} joints on {NLEG_MAX} legs; this robot has "
                             f"{nj} on {len(bot.desc.legs)} (run it with step='python')")
        P = self.P = KernelParams()
        P.dt, P.kappa, P.k_ref, P.mu = c.dt, c.kappa, c.k_ref, c.mu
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
        self._point(sim)
        self.S = KernelState()
        self.P_ref, self.S_ref = ctypes.byref(P), ctypes.byref(self.S)

    def _point(self, sim) -> None:
        """The state buffers the kernel reads and writes: the controller's and the detector's own."""
        self._cpg, self._det = sim.ctrl.state, sim.det.state
        self.P.cpg, self.P.det = ctypes.addressof(self._cpg), ctypes.addressof(self._det)

    def begin(self, sim, r) -> None:
        """This run() call's settings (the log: its rows' buffer, none for an empty one)."""
        P = self.P
        if sim.ctrl.state is not self._cpg or sim.det.state is not self._det:
            self._point(sim)
        P.n_steps, (P.push_start, P.push_end, P.push_force) = r.n_steps, r.push
        P.has_stop, P.stop_phase = r.stop_phase is not None, r.stop_phase or 0.0
        P.log_every, P.log_capacity = r.log_every, r.log.shape[0]
        P.log = r.log.__array_interface__["data"][0] if r.log.shape[0] else None
        P.warnings_before, P.tick_every = r.warnings_before, r.report_every if r.progress is not None else 0

    def run(self, sim, r) -> None:
        """Iterations in C until the run ends or the CPG would need Python. The controller's and the
        detector's state stay in their buffers; only the call's counters go in and out."""
        S, P = self.S, self.P
        self.begin(sim, r)
        while True:
            S.t, S.pushing, S.k, S.resume, S.n_rows = sim.d.time, r.pushing, r.k, r.resume, r.n_rows
            P.check_fall = not sim.fell
            code = self.fn(self.P_ref, self.S_ref)
            r.pushing, r.k, r.resume, r.n_rows = bool(S.pushing), S.k, bool(S.resume), S.n_rows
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
