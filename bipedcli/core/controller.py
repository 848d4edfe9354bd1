"""The CPG walking controller (paper, Fig. 1): a rhythmic DMP per joint on coupled oscillators, PD tracking.

Per control step (dt):

1. limb phases by eq 10 with the coupling matrix C of eq 11 and the reference
   coupling (see ``oscillators``); phi_ref advances at omega_ref;
2. each joint's DMP (eq 2, 4, 5) with tau_i = 1/omega_i and f = r g(phi_i), g read
   from a table over phase precomputed from the weights (eq 6 is linear in r);
3. PD tracking tau = kp (y - q) + kd (dy/dt - dq/dt), clipped to the torque limits, by
   MuJoCo actuators (``models/biped5.xml``): the controller sets their reference.

Heel strikes call ``heel_strike`` (eq 17-20, see ``phase_reset``). ``step`` uses
plain floats and the math module; the C kernel (``_cpgloop.c``) mirrors it.

The controller's state (phases, phi_ref, omega_ref, r, the DMPs' y, z, dy/dt, the stop's
posture) is one C structure, ``CPGState``: the C kernel reads and writes it in place
(no copy per call), the Python update reads and writes the same memory, and a snapshot
is a copy of it.
"""

from __future__ import annotations

import ctypes
import functools
import math
import struct
from dataclasses import dataclass, field

import numpy as np

from bipedcli.core.dmp import TWO_PI, steady_state_tables
from bipedcli.core.oscillators import REFERENCE_OFFSETS, C
from bipedcli.core.phase_reset import adapt_frequency, adaptation_gain, reset_phase
from bipedcli.core.weights import WeightFile
from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import Config

TABLE_SIZE = 2048
#: the former stop (sim.stop_posture strike_ahead) ends standing in double support with the hips this far either
#: side of their offset y_m (front leg flexed): measured on the spring boom, +-0.2 to 0.3 rad all come to rest
#: from 10 of 10 seeds; feet together (0) tips over
STOP_HIP_SPLIT_RAD = 0.25
#: the joints a state buffer holds at least (the C kernel's NJ_MAX, sim/_cpgloop.c): a robot with more
#: joints gets a larger buffer, which the kernel refuses (it then runs in Python)
NJ_MAX = 8


class CPGState(ctypes.Structure):
    """The controller's state as one C structure (``state_type(n)``: its fields for n joints).

    Equal when bit-equal; a copy (``copy``) is a snapshot."""

    def __eq__(self, other) -> bool:
        return type(other) is type(self) and bytes(self) == bytes(other)

    __hash__ = None

    def copy(self) -> "CPGState":
        return type(self).from_buffer_copy(self)

    def __reduce__(self):  # pickled (a snapshot sent to a worker) by its size and bytes
        return _state_from_bytes, (len(self.phi), bytes(self))


def _state_from_bytes(n: int, data: bytes) -> "CPGState":
    return state_type(n).from_buffer_copy(data)


@functools.lru_cache(maxsize=None)
def state_type(n: int) -> type:
    """The CPGState structure with arrays of ``n`` joints (the C kernel's CpgState for n = NJ_MAX)."""
    d, lg, a = ctypes.c_double, ctypes.c_long, ctypes.c_double * n
    return type("CpgState", (CPGState,), {"_fields_": [
        ("phi", a), ("phi_ref", d), ("omega_ref", d), ("r", d), ("y", a), ("z", a), ("yd", a),
        ("stopping", lg), ("r0", d), ("stand", a), ("ym_per_r", a), ("n_updates", lg)]})


def _scalar(name: str, kind=float) -> property:
    def get(self):
        return kind(getattr(self.state, name))

    def put(self, value) -> None:
        setattr(self.state, name, value)

    return property(get, put, doc=f"the state's {name} (in the state buffer)")


def _joints(name: str) -> property:
    def get(self) -> tuple[float, ...]:
        return self._vector.unpack_from(self._bytes, self._offsets[name])

    def put(self, values) -> None:
        self._views[name][:] = [float(v) for v in values]

    return property(get, put, doc=f"the state's {name}, one float per joint: read as a tuple (a copy: set the whole "
                                  "field to change it), written into the state buffer")


@dataclass(frozen=True)
class JointLayout:
    """The joints as the controller sees them: each one's kind and leg, the coupling of eq 11 and the
    reference offsets. ``bipedcli.robot.description.RobotDescription`` is one (the robot's); this default
    is the paper's 5-link biped, hip and knee of the left leg, then of the right."""

    kinds: tuple = ("hip", "knee", "hip", "knee")
    leg_of: tuple = (0, 0, 1, 1)
    coupling: np.ndarray = field(default_factory=lambda: C)
    offsets: np.ndarray = field(default_factory=lambda: REFERENCE_OFFSETS)


PAPER_LAYOUT = JointLayout()


@dataclass
class PrimitiveTables:
    """g(phi) = f / r on a phase grid, and the steady state y, z of eq 4-5 for r = 1, y_m = 0."""

    g: dict[str, list[float]]
    y: dict[str, np.ndarray]
    z: dict[str, np.ndarray]

    @classmethod
    def from_weights(cls, w: WeightFile, n: int = TABLE_SIZE, kinds=("hip", "knee"), held=(),
                     scale: dict | None = None, ranges: dict | None = None) -> "PrimitiveTables":
        """``held``: kinds that may lack a primitive (cpg.ankle_without_primitive: hold): a zero table, so that the
        joint stays at its offset y_m. ``scale``: a factor per kind on its pattern (cpg.<kind>_amplitude; eq 4-6 are
        linear in f, so the cycle about y_m scales by it); a kind not in it, or at 1, is the learned one as it is.
        ``ranges``: a peak-to-peak per kind (cpg.<kind>_range_rad) that the learned cycle (r = 1) is scaled to first,
        before ``scale``; a kind not in it, or None, keeps the recording's own."""
        g, y, z = {}, {}, {}
        missing = [k for k in dict.fromkeys(kinds) if k not in w.joints and k not in held]
        if missing:
            raise BipedError(f"the robot has {missing[0]} joints but the weights hold no {missing[0]} primitive: learn "
                             f"them (biped learn) from a recording with {missing[0]} markers (for the ankle: heel and "
                             "toe markers, demo.markers.heel/toe, or an ankle angle column), or hold the ankles at a fixed angle "
                             "(cpg.ankle_without_primitive=hold with cpg.ankle_offset_rad: our assumption)")
        for joint in dict.fromkeys(kinds):
            gj = w.primitive(joint).shape_table(n) if joint in w.joints else np.zeros(n)
            if (ranges or {}).get(joint) is not None and joint in w.joints:
                gj = gj * (ranges[joint] / learned_range(gj, w))
            if (scale or {}).get(joint, 1.0) != 1.0:
                gj = gj * scale[joint]
            y[joint], z[joint] = steady_state_tables(gj, w.alpha_z, w.beta_z)
            g[joint] = gj.tolist() + [float(gj[0])]  # closed: g[n] = g[0] (plain floats)
        return cls(g, y, z)

    def steady_state(self, kind: str, phi: float, r0: float, y_m: float) -> tuple[float, float]:
        """(y, z) on the DMP's limit cycle at phase phi: y = y_m + r0 Y(phi), z = r0 Z(phi)."""
        n = self.y[kind].size
        x = (phi % TWO_PI) * n / TWO_PI
        i = int(x) % n
        a = x - int(x)
        j = (i + 1) % n
        yy = self.y[kind][i] * (1 - a) + self.y[kind][j] * a
        zz = self.z[kind][i] * (1 - a) + self.z[kind][j] * a
        return y_m + r0 * yy, r0 * zz


def amplitudes(c) -> dict[str, float]:
    """Each joint kind's factor on r0 (cpg.hip_amplitude, knee_amplitude, ankle_amplitude; 1 = the paper's one r0)."""
    return {k: getattr(c, f"{k}_amplitude") for k in ("hip", "knee", "ankle")}


def ranges_of(c) -> dict[str, float | None]:
    """Each joint kind's peak-to-peak its pattern is normalised to (cpg.hip_range_rad, ...; None = the recording's)."""
    return {k: getattr(c, f"{k}_range_rad") for k in ("hip", "knee", "ankle")}


def learned_range(g: np.ndarray, w: WeightFile) -> float:
    """The peak-to-peak of the DMP's steady cycle y (r = 1, about y_m) for the shape table g."""
    span = float(np.ptp(steady_state_tables(g, w.alpha_z, w.beta_z)[0]))
    if not span > 0:
        raise BipedError("a joint's learned pattern is flat (peak-to-peak 0): it cannot be scaled to cpg.<kind>_range_rad")
    return span


def held_kinds(c) -> tuple[str, ...]:
    """The joint kinds held at their offset when the weights have no primitive for them (cpg.ankle_without_primitive)."""
    return ("ankle",) if c.ankle_without_primitive == "hold" else ()


def offset_of(kind: str, c, weights: WeightFile) -> float:
    """The offset y_m of eq 4 for a joint kind: the knees' the paper's (cpg.knee_offset_rad); the hips' and ankles'
    cpg.hip_offset_rad / cpg.ankle_offset_rad, or the demonstration's mean where that is null."""
    if kind == "knee":
        return c.knee_offset_rad
    given = getattr(c, f"{kind}_offset_rad")
    if given is None and kind not in weights.joints:
        raise BipedError(f"cpg.{kind}_without_primitive: hold needs cpg.{kind}_offset_rad (the recording has no "
                         f"{kind} angle to take its mean from)")
    return weights.joints[kind].y_m if given is None else given


class CPGController:
    """State and update of the CPG (a limb oscillator per joint + phi_ref) and the PD loop.

    The state lives in ``state`` (a ``CPGState``, shared with the C kernel): ``phi``, ``y``, ``z``,
    ``yd``, ``stand``, ``ym_per_r`` read it as tuples (one float per joint; assign the whole field to
    change one), ``phi_ref``, ``omega_ref``, ``r``, ``r0``, ``stopping``, ``n_updates`` are its scalars.

    ``layout``: the joints' kinds and legs, the coupling and offsets (a ``JointLayout``, or the robot's
    description); offsets y_m and primitives (the weight file's) go by kind, and so do the gains
    (pd.kp_<kind>, ...) unless ``gains`` gives the servo's.

    ``step`` is the readable implementation of the 1 kHz update (the C kernel,
    ``_cpgloop.c``, is the fast one; a test keeps them bit-identical). All limb
    oscillators run at one frequency, ``omega_ref`` (eq 18: every limb takes it).
    """

    def __init__(self, cfg: Config, weights: WeightFile, torque_limit: np.ndarray, dt: float,
                 layout=PAPER_LAYOUT, gains: tuple | None = None):
        c = cfg.cpg
        self.cfg = cfg
        self.dt = dt
        self.kinds = tuple(layout.kinds)
        self.leg_of = tuple(layout.leg_of)
        self.nj = NJ = len(self.kinds)
        self.tables = PrimitiveTables.from_weights(weights, kinds=self.kinds, held=held_kinds(c), scale=amplitudes(c),
                                                   ranges=ranges_of(c))
        self.y_m = [offset_of(k, c, weights) for k in self.kinds]
        self.alpha_z, self.beta_z = weights.alpha_z, weights.beta_z
        self.mu = weights.mu
        # the PD gains at each joint: the servo's as the model's actuators apply them (``gains``: robot.Biped's
        # joint_kp, joint_kd), else the config's by kind (pd.kp_<kind>, pd.kd_<kind>)
        if gains is None:
            gains = ([getattr(cfg.pd, f"kp_{k}") for k in self.kinds], [getattr(cfg.pd, f"kd_{k}") for k in self.kinds])
        self.kp, self.kd = [float(x) for x in gains[0]], [float(x) for x in gains[1]]
        self.limit = [float(x) for x in torque_limit]
        self.kappa, self.k_ref = c.coupling_gain, c.reference_gain
        self.coupling = np.asarray(layout.coupling, float).tolist()
        # the oscillator pairs i < j with C_ij and C_ji, in the order both implementations sum them
        self._pairs = [(i, j, self.coupling[i][j], self.coupling[j][i]) for i in range(NJ) for j in range(i + 1, NJ)]
        self.offsets = [float(x) for x in layout.offsets]
        self.g = [self.tables.g[k] for k in self.kinds]
        self.g_arrays = [np.array(g, float) for g in self.g]  # the same tables for the C kernel
        self.table_n = TABLE_SIZE
        # state: one buffer (shared with the C kernel), zero-filled
        self.state = state_type(max(NJ, NJ_MAX))()
        # each per-joint field's first NJ values as a ctypes array over the buffer (len NJ, items plain floats)
        self._views = {k: (ctypes.c_double * NJ).from_buffer(self.state, getattr(type(self.state), k).offset)
                       for k in ("phi", "y", "z", "yd", "stand", "ym_per_r")}
        self._bytes = memoryview(self.state).cast("B")  # the buffer's bytes (struct reads and writes them fastest)
        self._offsets = {k: getattr(type(self.state), k).offset for k in self._views}
        self._vector = struct.Struct(f"={NJ}d")  # one per-joint field, read at its offset
        # what ``step`` reads and writes, the buffer's first fields (phi, phi_ref, omega_ref, r, y, z, yd), at once
        gap = f"{8 * (len(self.state.phi) - NJ)}x"  # the unused joints' room (zeros, never written)
        self._core = struct.Struct(f"={NJ}d{gap}3d{NJ}d{gap}{NJ}d{gap}{NJ}d{gap}")
        if self._core.size != type(self.state).stopping.offset:
            raise RuntimeError("internal: the CPG state's layout is not the one step() reads")
        self.r0 = c.amplitude_r0
        self.omega_ref = c.omega0_rad_s
        self.r = self.r0
        self.y = self.y_m
        self.phase_reset = c.phase_reset
        self.adaptation = c.adaptation
        self.reset_offset = c.reset_offset_rad
        # stopping (``begin_stop``): r0 -> 0 and the offsets y_m follow r to a standing posture
        self.stand = self.y_m

    # ------------------------------------------------------------------ state
    phi, y, z, yd, stand, ym_per_r = (_joints(k) for k in ("phi", "y", "z", "yd", "stand", "ym_per_r"))
    phi_ref, omega_ref, r, r0 = (_scalar(k) for k in ("phi_ref", "omega_ref", "r", "r0"))
    stopping, n_updates = _scalar("stopping", bool), _scalar("n_updates", int)

    def start(self, phi_ref: float) -> None:
        """Switch the CPG on at phi_ref with every oscillator and DMP on its limit cycle."""
        self.phi_ref = phi_ref
        phi, y, z, yd = [], [], [], []
        w, r, r0 = self.omega_ref, self.r, self.r0
        for i in range(self.nj):
            phi.append(p := phi_ref + self.offsets[i])
            yi, zi = self.tables.steady_state(self.kinds[i], p, r0, self.y_m[i])
            y.append(float(yi))
            z.append(float(zi))
            yd.append(w * (zi + r * self._g(i, p)))
        self.phi, self.y, self.z, self.yd = phi, y, z, yd
        self.r = r0

    def desired_at(self, phi_ref: float) -> list[float]:
        """Joint angles of the CPG's limit cycle at phi_ref (the first step's hand-over posture)."""
        return [self.tables.steady_state(self.kinds[i], phi_ref + self.offsets[i], self.r0, self.y_m[i])[0]
                for i in range(self.nj)]

    def get_state(self) -> CPGState:
        """A copy of the state buffer (a snapshot; its fields by name, e.g. ``.omega_ref``)."""
        return self.state.copy()

    def set_state(self, s: CPGState) -> None:
        """The state buffer set to the snapshot ``s`` (in place: the kernel keeps pointing at it)."""
        if type(s) is not type(self.state):
            raise TypeError(f"a state of {type(self.state).__name__}, not {type(s).__name__}")
        ctypes.memmove(ctypes.addressof(self.state), ctypes.addressof(s), ctypes.sizeof(s))

    def standing_posture(self, front: int, hip_split: float = STOP_HIP_SPLIT_RAD,
                         knee_split: float = 0.0) -> list[float]:
        """Double support with the ``front`` leg (0 left, 1 right) ahead: hips at y_m +- ``hip_split`` (the front
        one flexed), the front knee ``knee_split`` straighter than its y_m and the rear one as much more flexed;
        the other joints at y_m."""
        def angle(y, kind, leg):
            sign = 1.0 if leg == front else -1.0
            return y + sign * hip_split if kind == "hip" else y - sign * knee_split if kind == "knee" else y

        return [angle(y, k, leg) for y, k, leg in zip(self.y_m, self.kinds, self.leg_of)]

    def begin_stop(self, stand: list[float]) -> None:
        """Bring the CPG to rest in the posture ``stand`` (one angle per joint).

        eq 2 with r0 = 0 takes the amplitude r to 0 at the rate mu omega; the offsets of eq 4
        move with it, y_m(r) = stand + r (y_m - stand) / r_now: continuous now, ``stand`` at r = 0.
        The oscillators keep their phases (their output vanishes with r); eq 17-19 no longer act.
        """
        if self.stopping or self.r <= 0:
            return
        self.ym_per_r = [(self.y_m[i] - stand[i]) / self.r for i in range(self.nj)]
        self.stand = [float(x) for x in stand]
        self.r0 = 0.0
        self.stopping = True

    def retarget_stop(self, stand: list[float]) -> None:
        """While stopping, move the posture the offsets go to (``begin_stop``'s) to ``stand``: continuous now,
        y_m(r) = stand + r (y_m(now) - stand) / r_now, ``stand`` at r = 0 (at r = 0 already: ``stand`` at once)."""
        if not self.stopping:
            return
        r, old, per = self.r, self.stand, self.ym_per_r
        now = [old[i] + r * per[i] for i in range(self.nj)]
        self.ym_per_r = [(now[i] - stand[i]) / r if r > 0 else 0.0 for i in range(self.nj)]
        self.stand = [float(x) for x in stand]

    def _g(self, i: int, phi: float) -> float:
        """g_i(phi), linear interpolation in the table (the C kernel's ``lookup``)."""
        x = (phi % TWO_PI) * (self.table_n / TWO_PI)
        if x != x:  # a non-finite phase (a diverged CPG)
            return math.nan
        k = int(x)
        tab = self.g[i]
        return tab[k] + (x - k) * (tab[k + 1] - tab[k])

    # ------------------------------------------------------------------ events (eq 17-20)
    def heel_strike(self, leg: int, step_period: float | None) -> None:
        """A heel strike of ``leg`` (0 left, 1 right); ``step_period`` since the other leg's strike, or None."""
        c = self.cfg.cpg
        if self.stopping:
            return
        if self.phase_reset:
            target = reset_phase(leg, self.reset_offset)
            # keep phi_ref continuous in its number of turns: jump by the wrapped difference (times the
            # reset gain k: 1 = eq 17's full reset, bit for bit, since 1.0 * d == d)
            d = (target - self.phi_ref + math.pi) % TWO_PI - math.pi
            self.phi_ref += c.reset_gain * d
        if self.adaptation and step_period is not None and step_period > 0:
            self.n_updates += 1
            k = adaptation_gain(self.n_updates, c.adaptation_gain, c.anneal, c.anneal_k0)
            self.omega_ref = adapt_frequency(self.omega_ref, step_period, k)

    # ------------------------------------------------------------------ the 1 kHz update
    def step(self) -> None:
        """Advance the CPG and DMPs by dt: the desired angles y and velocities yd (tracked by the PD servo).

        The C kernel (``_cpgloop.c``, ``cpg_step``) does the same operations in the same order, on the
        same state buffer; here its values are read into plain floats and written back.
        """
        S, NJ, views = self.state, self.nj, self._views
        vals = self._core.unpack_from(self._bytes)  # phi, phi_ref, omega_ref, r, y, z, yd
        phi, (pr, w, r) = vals[:NJ], vals[NJ:NJ + 3]
        dt = self.dt
        dtw, dtk, dtr = dt * w, dt * self.kappa, dt * self.k_ref
        sin = math.sin
        # eq 10-11: sum_j C_ij sin(phi_j - phi_i), each pair's sine once (sin(phi_i - phi_j) = -that)
        coupling = [0.0] * NJ
        for i, j, cij, cji in self._pairs:
            v = sin(phi[j] - phi[i])
            coupling[i] += cij * v
            coupling[j] += cji * -v
        phi_ref = pr + dt * w
        # eq 2 (one shared amplitude: all four canonical systems have the same r dynamics)
        r = r + dtw * (-self.mu * (r - S.r0))
        y, z, yd = list(vals[NJ + 3:2 * NJ + 3]), list(vals[2 * NJ + 3:3 * NJ + 3]), [0.0] * NJ
        bz = self.beta_z
        dtwaz = dtw * self.alpha_z
        g = self._g
        # the offsets: the walking ones, or while stopping those that follow r (the C kernel: the same)
        ym = self.y_m if not S.stopping else [views["stand"][i] + r * views["ym_per_r"][i] for i in range(NJ)]
        new = [0.0] * NJ
        for i in range(NJ):
            # eq 10 with the reference coupling k_ref sin(phi_ref + psi_i - phi_i)
            new[i] = p = phi[i] + (dtw + dtk * coupling[i] + dtr * sin(pr + self.offsets[i] - phi[i]))
            # eq 4-5 with f = r g(phi), tau = 1 / omega
            f = r * g(i, p)
            zi = z[i]
            ydot = w * (zi + f)
            z[i] = zi + dtwaz * (bz * ym[i] - bz * y[i] - zi)
            y[i] += dt * ydot
            yd[i] = ydot
        self._core.pack_into(self._bytes, 0, *new, phi_ref, w, r, *y, *z, *yd)

    def torques(self, target, target_vel, q, v) -> tuple[float, ...]:
        """The PD servo's joint torques kp (y - q) + kd (dy/dt - dq/dt), clipped (what the actuators apply)."""
        out = []
        for i in range(self.nj):
            u = self.kp[i] * (target[i] - q[i]) + self.kd[i] * (target_vel[i] - v[i])
            out.append(max(-self.limit[i], min(self.limit[i], u)))
        return tuple(out)
