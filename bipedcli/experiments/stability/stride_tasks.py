"""The stride map's episodes as tasks (``sim.task``), driven by the walker's aligned stepping.

``StrideMap``: from the section with coordinates x, ``n`` strides of one continuous fork, the section's
coordinates after each (the return map P and its powers; ``Walker.strides``). ``PushFork``: from the
section, walk to phi_ref = the phase, push the torso, walk on until ``n_strides`` left heel strikes
(``Walker.push_fork``, the PRC's forks). Both are run by ``run_task(sim, task, advance=walker.advance)``: a
stretch ends at ``n_events`` heel strikes (the last of ``leg``) or at a reference phase, stepped with the
touchdowns aligned to the grid (``Walker.run_until``). A fall is the walker's ``Fell`` (raised), not an
early end.
"""

from __future__ import annotations

import numpy as np

from bipedcli.sim.records import NO_PUSH, Push
from bipedcli.sim.task import Stretch, Task


class StrideMap(Task):
    """``n`` strides from the section x under ``cond`` (``result``: the section coordinates after each)."""

    def __init__(self, walker, tmpl, x: np.ndarray, cond, n: int):
        self.walker, self.tmpl, self.x, self.cond, self.n = walker, tmpl, x, cond, n
        self.out: list[np.ndarray] = []

    def initialize_episode(self, sim) -> None:
        w, tmpl, x, cond = self.walker, self.tmpl, self.x, self.cond
        snap = w.apply(tmpl, x, cond)
        ref0 = float(x[cond.names.index("phi_ref")]) if not cond.phase_reset else None
        w.start(snap, cond, tmpl.t_event, ref0, tmpl.step_s)
        self.out = []

    def before_step(self, sim) -> Stretch | None:
        return Stretch(n_events=1, leg="L") if len(self.out) < self.n else None

    def after_step(self, sim) -> None:
        self.out.append(self.walker.section()[0])

    def should_stop(self, sim) -> bool:
        return False

    def result(self, sim) -> list[np.ndarray]:
        return self.out


class PushFork(Task):
    """From the section x: to phi_ref = ``phase`` (the next time), a push of ``force`` N for ``duration`` s
    (none if force = 0), on until ``n_strides`` left heel strikes since the start (``result``: the events and
    the push's start time)."""

    def __init__(self, walker, tmpl, x: np.ndarray, cond, phase: float, force: float, duration: float,
                 n_strides: int):
        self.walker, self.tmpl, self.x, self.cond = walker, tmpl, x, cond
        self.phase, self.force, self.duration, self.n_strides = phase, force, duration, n_strides
        self.t0: float | None = None
        self.approaching = False

    def initialize_episode(self, sim) -> None:
        w, tmpl = self.walker, self.tmpl
        snap = w.apply(tmpl, self.x, self.cond)
        w.start(snap, self.cond, tmpl.t_event, tmpl.phi_ref0, tmpl.step_s)
        self.t0, self.approaching = None, self.force != 0.0

    def before_step(self, sim) -> Stretch | None:
        if self.approaching:
            return Stretch(stop_at_phase=self.phase)
        if sum(e.leg == "L" for e in self.walker.events) < self.n_strides:
            return Stretch(n_events=1, leg="L")
        return None

    def after_step(self, sim) -> None:
        if self.approaching:
            self.approaching = False
            self.t0 = sim.time
            sim.push = Push.starting(self.t0, self.duration, float(self.force))

    def should_stop(self, sim) -> bool:
        return False

    def result(self, sim) -> tuple[list, float | None]:
        sim.push = NO_PUSH
        return list(self.walker.events), self.t0
