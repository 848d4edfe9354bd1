"""Forks of the closed loop for the stride map: the simulation with touchdowns aligned to the grid (see the package docstring), its state as a vector, pushes."""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.stability.options import (
    DETECTION_LAG_STEPS,
    TWO_PI,
    AnalyzeConfig,
    Condition,
)
from bipedcli.experiments.stability.stride_tasks import PushFork, StrideMap
from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import Config
from bipedcli.sim.loop import WalkSimulation
from bipedcli.sim.records import NO_PUSH, WITH_RESET
from bipedcli.sim.task import Stretch, run_task


@dataclass
class Event:
    leg: str  # "L" | "R"
    time_s: float  # the touchdown: detection time - DETECTION_LAG_STEPS steps
    detected_s: float  # the simulation's heel strike (a grid point)
    x_m: float  # the striking foot's horizontal position at the detection
    step_s: float | None  # time since the previous event
    aligned: bool  # the step grid was aligned to this touchdown


@dataclass
class Template:
    """A snapshot at the section (``section_delay`` after a left touchdown) and its coordinates."""

    snap: dict
    x: np.ndarray  # in the coordinates of ``condition``
    condition: str
    t_event: float  # the touchdown before the section
    phi_ref0: float | None = None  # phi_ref at the section, where it is a coordinate (wrapping reference)
    step_s: float | None = None  # the step period before the section (when to expect the next heel strike)


class Fell(BipedError):
    pass


class Walker:
    """A WalkSimulation whose forks meet every touchdown at the same point of the step grid.

    MuJoCo steps 1 ms at a time and a contact acts from the first step that finds the foot in
    the floor, with the full damping force at once. So the impulse of an impact, and the step
    of its detection, jump when a perturbation moves the touchdown across a grid point: the
    stride map is a staircase, and a finite difference inside one stair sees a system that
    does not exist in continuous time (multipliers of 4 here, for a gait that converges). The
    walker therefore predicts each touchdown from the foot's height (a parabola through the
    last three steps) and shortens the step before it (physics and CPG alike) so that the
    touchdown falls exactly half a step before a grid point, the simulation's mean phase. Then
    every fork meets the impact the same way, detection comes one step later, the reset and
    the measured period move continuously with the state, and the map is smooth.

    That is enough for a point foot (a sphere: one contact point, its touchdown the heel strike).
    A foot with a sole (a capsule, a box: ``many_points``) makes and breaks contact at several
    points during the stance: the heel strikes, the forefoot slaps down a few ms later, and at
    push-off the toe rests on the floor with nearly no force, leaves it and touches it again
    (a soft contact holds most of its load at zero penetration, so a resting point chatters).
    Each of those is a jump of the contact force met at a grid point, a staircase in the map
    like the heel strike's. The walker therefore follows every contact point of the feet (those
    MuJoCo's collision with the ground finds on a copy of the model with a margin) and steps
    one by one through the whole stride: when a step makes a point cross its onset distance,
    either way, the step is taken back and shortened so that the crossing (interpolated in the
    step) falls half a step before a grid point, as the heel strike's. ``unaligned_contacts``
    counts the crossings that could not be met so (two within one step).
    """

    FINE_WINDOW_S = 0.012  # step one by one from this long before an expected heel strike
    LATE_S = 0.6  # no heel strike this long after the expected time: the gait has stopped
    POINT_MARGIN_M = 0.02  # a sole's contact points are followed from this high above the ground

    def __init__(self, cfg: Config, weights: WeightFile, acfg: AnalyzeConfig):
        self.cfg, self.acfg = cfg, acfg
        self.sim = WalkSimulation(cfg, weights)
        self.m, self.d = self.sim.m, self.sim.d
        self.dt = float(self.m.opt.timestep)
        self.n_delay = max(2, int(round(acfg.section_delay_s / self.dt)))
        self._scratch = mujoco.MjData(self.m)

        m, bot = self.m, self.sim.bot
        self.feet = [m.geom(n).id for n in bot.desc.feet]
        self._leg_of = {f: leg for leg, f in reversed(list(enumerate(self.feet)))}  # as feet.index(f)
        self.radius = [float(m.geom_size[g, 0]) for g in self.feet]
        # the ground: static geoms a foot can touch (the distance to them is the touchdown's clock)
        f = self.feet[0]
        self.ground = [g for g in range(m.ngeom) if m.body_weldid[m.geom_bodyid[g]] == 0
                       and (m.geom_contype[g] & m.geom_conaffinity[f] or m.geom_conaffinity[g] & m.geom_contype[f])]
        self._fromto = np.zeros(6)
        self.sites = list(bot.foot_site)
        # a foot with a sole: its contact points, from collisions on a copy of the model whose feet have a margin
        self.many_points = bool(self.ground) and any(int(m.geom_type[g]) != int(mujoco.mjtGeom.mjGEOM_SPHERE)
                                                      for g in self.feet)
        self._pm = copy.copy(m)
        for g in self.feet:
            self._pm.geom_margin[g] += self.POINT_MARGIN_M
        self._pd = mujoco.MjData(self._pm)
        # the arrays _points reads each step, as views made once (mjData's arrays stay where they are)
        self._qpos_views = (self._pd.qpos, self.d.qpos)
        self._frame_views = (self._pd.geom_xpos, self._pd.geom_xmat)
        # a contact acts below the pair's margin - gap (each the larger of the two geoms', as MuJoCo's)
        self._onset = {(f, g): float(max(m.geom_margin[f], m.geom_margin[g]) - max(m.geom_gap[f], m.geom_gap[g]))
                       for f in self.feet for g in self.ground}
        self._pts: dict | None = None  # the contact points of the current state
        self._next_id = 0
        self.pending: set = set()  # points whose crossing was aligned and has not happened yet
        self.unaligned_contacts = 0
        # the state vector's physics: the boom's z and pitch and the joints (not x), all velocities
        self.q_idx = [bot.qpos_z, bot.qpos_pitch, *bot.joint_qpos]
        self.v_idx = [bot.qvel_x, bot.qvel_z, bot.qvel_pitch, *bot.joint_qvel]
        self.nj = self.sim.ctrl.nj
        self.events: list[Event] = []
        self.t_event: float | None = None
        self.step_est: float | None = None
        self.hist: list[tuple] = []
        self.aligned = [False, False]
        self.unaligned = 0
        self.cond = Condition.of(WITH_RESET, cfg)
        self.ref0: float | None = None

    # ---------------------------------------------------------------- state <-> coordinates
    def vector(self, cond: Condition | None = None) -> np.ndarray:
        """The current state in ``cond``'s coordinates (phi_ref, when one, wrapped near ``self.ref0``)."""
        cond = cond or self.cond
        d, c = self.d, self.sim.ctrl
        v = list(d.qpos[self.q_idx]) + list(d.qvel[self.v_idx])
        v += [p - c.phi_ref for p in c.phi]
        if not cond.phase_reset:
            ref = c.phi_ref if self.ref0 is None else self.ref0
            v.append(ref + _wrap(c.phi_ref - ref))
        if cond.adaptation:
            v.append(c.omega_ref)
        v.append(c.r)
        v += list(c.y) + list(c.z)
        return np.array(v, float)

    def apply(self, tmpl: Template, x: np.ndarray, cond: Condition) -> dict:
        """A snapshot: the template with the coordinates ``x`` (of ``cond``)."""
        sim, d, c = self.sim, self.d, self.sim.ctrl
        sim.restore(tmpl.snap)
        x = np.asarray(x, float)
        omega0 = c.omega_ref
        nq, nv, nj = len(self.q_idx), len(self.v_idx), self.nj
        d.qpos[self.q_idx] = x[0:nq]
        d.qvel[self.v_idx] = x[nq:nq + nv]
        k = nq + nv
        rel = x[k:k + nj]
        k += nj
        if not cond.phase_reset:
            c.phi_ref = c.phi_ref + _wrap(float(x[k]) - c.phi_ref)
            k += 1
        if cond.adaptation:
            c.omega_ref = float(x[k])
            if cond.phase_reset:  # reset at the detection, then n_delay - 1 steps at omega_ref
                c.phi_ref += (c.omega_ref - omega0) * (self.n_delay - 1) * c.dt
            k += 1
        c.phi = [c.phi_ref + float(r) for r in rel]
        if isinstance(getattr(c, "omega", None), list):
            c.omega = [c.omega_ref] * nj
        c.r = float(x[k])
        c.y = [float(v) for v in x[k + 1:k + 1 + nj]]
        c.z = [float(v) for v in x[k + 1 + nj:k + 1 + 2 * nj]]
        mujoco.mj_forward(self.m, d)
        return sim.snapshot()

    # ---------------------------------------------------------------- running with aligned touchdowns
    def start(self, snap: dict, cond: Condition, t_event: float | None, ref0: float | None = None,
              step_s: float | None = None) -> None:
        """Restore ``snap`` under ``cond``; ``t_event``: the last touchdown (None: unknown); ``step_s``:
        the last step period (None: pi / omega_ref)."""
        sim = self.sim
        sim.restore(snap)
        cond.apply(sim.ctrl)
        sim.push = NO_PUSH
        self.cond = cond
        self.t_event = t_event
        self.step_est = step_s
        self.events = []
        self.hist = []
        self.aligned = [False, False]
        self._pts, self._next_id, self.pending = None, 0, set()
        if ref0 is None and not cond.phase_reset:
            ref0 = sim.ctrl.phi_ref % TWO_PI  # phi_ref as a coordinate: near this, in [ref0 - pi, ref0 + pi)
        self.ref0 = ref0

    def _feet(self) -> tuple:
        """(time, left and right foot's distance to the ground) of the current state."""
        s = self._scratch
        s.qpos[:] = self.d.qpos
        mujoco.mj_kinematics(self.m, s)
        out = [self.sim.time]
        for leg in (0, 1):
            if self.ground:
                out.append(min(mujoco.mj_geomDistance(self.m, s, self.feet[leg], g, 0.05, self._fromto)
                               for g in self.ground))
            else:
                out.append(float(s.site_xpos[self.sites[leg], 2]) - self.radius[leg])
        return tuple(out)

    def _align(self) -> bool:
        """Shorten the coming step if a foot touches down within two steps: True if it did."""
        h = self.hist
        if len(h) < 3:
            return False
        dt = self.dt
        t = h[-1][0]
        for leg in (0, 1):
            if self.aligned[leg]:
                continue
            ts = np.array([h[-3][0], h[-2][0], h[-1][0]]) - t
            hs = np.array([h[-3][1 + leg], h[-2][1 + leg], h[-1][1 + leg]])
            if not (hs[2] > 0.0 and hs[2] < hs[1]):
                continue
            a, b, c0 = np.polyfit(ts, hs, 2)
            roots = np.roots([a, b, c0]) if abs(a) > 1e-12 else np.array([-c0 / b])
            roots = roots[np.isreal(roots)].real
            roots = roots[roots > 0]
            if roots.size == 0:
                continue
            t_c = float(roots.min())
            target = t_c + (DETECTION_LAG_STEPS - 1.0) * dt  # the grid point half a step after touchdown
            if target >= 2 * dt:
                continue
            frac = target - dt if target > dt else target
            self.aligned[leg] = True
            if frac > 1e-9:
                self.sim.partial_step(frac)
                self.hist.append(self._feet())
            return True
        return False

    def _points(self, before: dict | None) -> dict:
        """The feet's contact points now: {id: (leg, ground geom, position along the foot geom's x axis,
        distance above the onset)}; a point keeps the id of the nearest one of ``before`` (its foot and
        ground, the points' order kept), a new point takes a new id."""
        s = self._pd
        q, q_sim = self._qpos_views
        q[:] = q_sim
        mujoco.mj_kinematics(self._pm, s)
        mujoco.mj_collision(self._pm, s)
        found: dict = {}
        con, onset, frames = s.contact, self._onset, {}  # the contacts' fields as lists (numpy is slow on 3-vectors)
        fields = (con.geom1.tolist(), con.geom2.tolist(), con.pos.tolist(), con.dist.tolist()) if s.ncon else ()
        xpos, xmat = self._frame_views
        for g1, g2, pos, dist in zip(*fields):
            f, g = (g1, g2) if (g1, g2) in onset else (g2, g1)
            if (f, g) in onset:
                if f not in frames:
                    frames[f] = (xpos[f].tolist(), xmat[f].tolist())
                (x0, x1, x2), (a0, _, _, a1, _, _, a2, _, _) = frames[f]
                # along the foot geom's x axis (its frame's first column), summed as numpy's 3-vector dot product
                local = (pos[0] - x0) * a0 + (pos[1] - x1) * a1 + (pos[2] - x2) * a2
                found.setdefault((self._leg_of[f], g), []).append((local, dist - onset[(f, g)]))
        old_of: dict = {}  # before's points by foot and ground: (position, id)
        for k, v in (before or {}).items():
            old_of.setdefault((v[0], v[1]), []).append((v[2], k))
        out = {}
        for (leg, g), pts in found.items():
            pts.sort()
            old = sorted(old_of.get((leg, g), ()))
            tol = 0.5 * min(b[0] - a[0] for a, b in zip(old, old[1:])) if len(old) > 1 else math.inf
            taken: set = set()
            for local, dist in pts:  # the nearest point of before within half their spacing, else a new one
                free = [(abs(lo - local), k) for lo, k in old if k not in taken]
                near = min(free) if free else None
                if near is not None and near[0] <= tol:
                    k = near[1]
                else:
                    k, self._next_id = self._next_id, self._next_id + 1
                taken.add(k)
                out[k] = (leg, g, local, dist)
        return out

    def _touchdown(self, before: dict, k) -> None:
        """Point ``k`` (of ``before``) is met aligned: if it is its foot's first contact, the foot's touchdown is."""
        leg, _, _, dist = before[k]
        if dist > 0.0 and all(v[3] > 0.0 for v in before.values() if v[0] == leg):
            self.aligned[leg] = True

    def _point_step(self) -> Event | None:
        """One step of a fork with soles: taken back and shortened when it makes a contact point cross its
        onset (the crossing then half a step before the grid point: see the class)."""
        sim, dt = self.sim, self.dt
        before = self._pts if self._pts is not None else self._points(None)
        snap = sim.snapshot()
        n0 = len(sim.strikes)
        sim.run(dt)
        if sim.fell:
            raise Fell(f"the robot fell at t = {sim.fall_time:.3f} s ({sim.fall_reason})")
        after = self._points(before)
        cross = sorted((b[3] / (b[3] - a[3]), k) for k, a in after.items()
                       if (b := before.get(k)) is not None and (b[3] > 0.0) != (a[3] > 0.0))
        if cross:
            if any(k in self.pending for _, k in cross):  # the crossing aligned before: as planned
                self.unaligned_contacts += sum(k not in self.pending for _, k in cross)
                self.pending -= {k for _, k in cross}
            else:
                frac_c, k = cross[0]
                target = (frac_c + DETECTION_LAG_STEPS - 1.0) * dt  # the grid point half a step after it
                frac = target - dt if target > dt else target
                self._touchdown(before, k)
                if 1e-6 * dt < frac < (1.0 - 1e-6) * dt:  # else the step met it half a step before its end
                    sim.restore(snap)
                    sim.partial_step(frac)
                    self._pts = part = self._points(before)
                    passed = [j for j, a in part.items() if (b := before.get(j)) is not None
                              and (b[3] > 0.0) != (a[3] > 0.0)]
                    self.unaligned_contacts += sum(j != k for j in passed)
                    if k not in passed:
                        self.pending.add(k)
                    return None
                self.unaligned_contacts += len(cross) - 1
        self._pts = after
        if len(sim.strikes) > n0:
            return self._on_strike(sim.strikes[-1])
        return None

    def _fine_step(self) -> Event | None:
        sim = self.sim
        if self.many_points:
            return self._point_step()
        self.hist.append(self._feet())
        if len(self.hist) > 16:
            del self.hist[:8]
        self._align()
        n0 = len(sim.strikes)
        sim.run(self.dt)
        if sim.fell:
            raise Fell(f"the robot fell at t = {sim.fall_time:.3f} s ({sim.fall_reason})")
        if len(sim.strikes) > n0:
            return self._on_strike(sim.strikes[-1])
        return None

    def _on_strike(self, s) -> Event:
        leg = 0 if s.leg == "L" else 1
        t_e = s.time_s - DETECTION_LAG_STEPS * self.dt
        step = t_e - self.t_event if self.t_event is not None else None
        ev = Event(s.leg, t_e, float(s.time_s), float(s.x_m), step, self.aligned[leg])
        if not ev.aligned:
            self.unaligned += 1
        self.events.append(ev)
        self.t_event = t_e
        if step is not None and step > 0:
            self.step_est = step
        self.aligned = [False, False]
        return ev

    def run_until(self, t_end: float | None = None, phase: float | None = None, n_events: int | None = None,
                  leg: str | None = None) -> Event | None:
        """Advance until time ``t_end``, phi_ref reaching ``phase`` (the next time, as
        ``WalkSimulation.run(stop_at_phase)``), or ``n_events`` more heel strikes (the last of
        ``leg``, when given). Returns the last event handled."""
        sim, dt = self.sim, self.dt
        c = sim.ctrl
        stop_pr = None
        if phase is not None:
            stop_pr = c.phi_ref + (phase - c.phi_ref) % TWO_PI
            if stop_pr - c.phi_ref < 1e-9:
                stop_pr += TWO_PI
        n_target = None if n_events is None else len(self.events) + n_events
        last = None

        def done() -> bool:
            if t_end is not None and sim.time >= t_end - 0.5 * dt:
                return True
            if stop_pr is not None and c.phi_ref >= stop_pr:
                return True
            if n_target is not None and len(self.events) >= n_target and (leg is None or self.events[-1].leg == leg):
                return True
            return False

        while not done():
            period = self.step_est or math.pi / max(c.omega_ref, 1e-3)
            t_exp = sim.time if self.t_event is None else self.t_event + period
            if sim.time > t_exp + self.LATE_S:
                raise Fell(f"no heel strike from t = {self.t_event:.3f} s to {sim.time:.3f} s: the gait stopped")
            limit = sim.time if self.many_points else t_exp - self.FINE_WINDOW_S
            if t_end is not None:
                limit = min(limit, t_end)
            n = int(round((limit - sim.time) / dt))
            if n >= 2:
                snap = sim.snapshot()
                n0 = len(sim.strikes)
                sim.run(n * dt, stop_at_phase=phase if stop_pr is not None else None)
                if sim.fell:
                    raise Fell(f"the robot fell at t = {sim.fall_time:.3f} s ({sim.fall_reason})")
                if len(sim.strikes) > n0:  # earlier than expected: again, step by step
                    sim.restore(snap)
                    self.hist = []
                    while len(sim.strikes) <= n0 and not (stop_pr is not None and c.phi_ref >= stop_pr):
                        ev = self._fine_step()
                        last = ev or last
                continue
            last = self._fine_step() or last
        return last

    def section(self) -> tuple[np.ndarray, dict, Event]:
        """After a left heel strike: advance to the section, ``n_delay - 1`` steps after its
        detection (``n_delay - 1/2`` after the touchdown); return the coordinates, the snapshot
        there and the event."""
        ev = self.events[-1]
        if ev.leg != "L":
            raise ValueError("section() follows a left heel strike")
        t_sec = ev.detected_s + (self.n_delay - 1) * self.dt
        if not self.many_points:
            self.run_until(t_end=t_sec)
        else:  # steps shortened since the detection (contact points met): the last one ends at the section
            sim, dt = self.sim, self.dt
            while t_sec - sim.time > dt - 1e-12:
                self.run_until(t_end=sim.time + dt)
            rest = t_sec - sim.time
            if rest > 1e-12:
                sim.partial_step(rest)
                self._pts = self._points(self._pts)
        return self.vector(), self.sim.snapshot(), ev

    # ---------------------------------------------------------------- pushes
    def push_fork(self, tmpl: Template, x: np.ndarray, cond: Condition, phase: float, force: float,
                  duration: float, n_strides: int) -> tuple[list[Event], float | None]:
        """From the section with coordinates x: walk to phi_ref = ``phase`` (the next time), push the
        torso with ``force`` N for ``duration`` s (none if force = 0), walk on until ``n_strides``
        left heel strikes since the start. Returns the events and the push's start time (the ``PushFork`` task)."""
        task = PushFork(self, tmpl, x, cond, phase, force, duration, n_strides)
        return run_task(self.sim, task, advance=self.advance)

    # ---------------------------------------------------------------- the return map
    def stride(self, tmpl: Template, x: np.ndarray, cond: Condition) -> np.ndarray:
        """P(x): one stride from the section with coordinates x back to the section."""
        return self.strides(tmpl, x, cond, 1)[0]

    def strides(self, tmpl: Template, x: np.ndarray, cond: Condition, n: int) -> list[np.ndarray]:
        """The section coordinates after each of ``n`` strides of one continuous fork from x (the ``StrideMap``
        task)."""
        return run_task(self.sim, StrideMap(self, tmpl, x, cond, n), advance=self.advance)

    def advance(self, sim, st: Stretch) -> None:
        """A task's stretch, stepped with the touchdowns aligned (``run_until``): to ``st.n_events`` heel
        strikes (the last of ``st.leg``) or phi_ref = ``st.stop_at_phase``, or for ``st.duration_s``."""
        t_end = None if st.duration_s is None else sim.time + st.duration_s
        self.run_until(t_end=t_end, phase=st.stop_at_phase, n_events=st.n_events, leg=st.leg)


def _wrap(a: float) -> float:
    return (a + math.pi) % TWO_PI - math.pi


def first_template(walker: Walker, snap: dict, cond: Condition | None = None) -> Template:
    """From a walking snapshot: on (under ``cond``, default phase resetting) to the second left
    heel strike and its section."""
    cond = cond or Condition.of(WITH_RESET, walker.cfg)
    walker.start(snap, cond, None)
    walker.run_until(n_events=2)  # then the touchdowns are aligned and the period known
    walker.run_until(n_events=1, leg="L")
    x, snap2, ev = walker.section()
    return Template(snap2, x, cond.name, ev.time_s, walker.ref0, ev.step_s)
