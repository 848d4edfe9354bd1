"""What an episode does, apart from the physics and the controller (cf. dm_control's ``Task``).

``WalkSimulation`` is the closed loop (the robot, the CPG, the detector, the first step); a ``Task`` says
what one episode of it does: where it starts (``initialize_episode``: a snapshot restored, a condition put on
the controller), what the loop runs next (``before_step``: a ``Stretch``, a duration and optionally the
reference phase to stop at, or None when the episode is over; a push or a wrench set for it), what it
looks at after each stretch (``after_step``), what it does at a confirmed heel strike (``on_strike``,
called by the loop), when it ends early (``should_stop``: by default a fall) and what it gives back
(``result``). ``run_task`` drives any task on a simulation.

A stretch is the loop's unit, not one physics step: inside it the loop runs its iterations (in C or in
Python, bit-identical) and returns to Python only at heel strikes, a fall or a stop, so a task's hooks cost
nothing per step. The tasks: ``Walk`` here (a walk of a given duration, logged), ``sim.crossing.Crossing``
(a walk over the terrain's feature, its verdict the result), ``sim.stop.Stop`` (a
stop at sim.stop_at_s: the loop holds it and calls its ``on_strike`` whatever task runs),
``experiments.trials.Warmup`` (the walk to the converged gait the trials fork from) and ``PushTrial`` (a
push, its survival), ``experiments.stumble.StumbleTrial`` (the swing foot caught), and the stride map's
``experiments.stability.stride_tasks.StrideMap`` / ``PushFork``, driven by the walker's aligned stepping
(``run_task(..., advance=walker.advance)``; a heel strike it undoes by restoring a snapshot has been seen by
``on_strike`` too).
"""

from __future__ import annotations

from dataclasses import dataclass

from bipedcli.sim.records import Strike


@dataclass(frozen=True)
class Stretch:
    """The loop's next piece: ``duration_s`` of simulated time, or less if phi_ref reaches ``stop_at_phase``
    (mod 2 pi, the next time) first; ``log_every`` / ``progress`` as ``WalkSimulation.run`` takes them.
    A driver with heel-strike events (the stride map's, ``experiments.stability.walker.Walker.advance``)
    also takes ``n_events`` more heel strikes (the last of ``leg``) as the end, and no duration."""

    duration_s: float | None = None
    stop_at_phase: float | None = None
    log_every: int | None = None
    progress: object = None
    n_events: int | None = None
    leg: str | None = None


class Task:
    """An episode's hooks (all optional but ``before_step``)."""

    def initialize_episode(self, sim) -> None:
        """Before the first stretch: restore, set the condition, clear what is applied."""

    def before_step(self, sim) -> Stretch | None:
        """The next stretch to run (and what is applied during it), or None: the episode is over."""
        raise NotImplementedError

    def after_step(self, sim) -> None:
        """After each stretch."""

    def on_strike(self, sim, strike: Strike) -> None:
        """At each confirmed heel strike (after the loop has recorded it and applied eq 17-19)."""

    def should_stop(self, sim) -> bool:
        """The episode ends early (checked before each stretch): by default when the robot has fallen."""
        return sim.fell

    def result(self, sim):
        """What the episode gives back."""
        return None


def run_stretch(sim, st: Stretch) -> None:
    """The loop's own driver: ``WalkSimulation.run`` for the stretch."""
    sim.run(st.duration_s, log_every=st.log_every, progress=st.progress, stop_at_phase=st.stop_at_phase)


def run_task(sim, task: Task, advance=None):
    """Drive ``task`` on ``sim`` (a ``WalkSimulation``): its hooks in order, the loop between them
    (``advance(sim, stretch)``: ``run_stretch``, or another driver of the same loop, e.g. the stride map's)."""
    advance = advance or run_stretch
    prev, sim.task = getattr(sim, "task", None), task
    try:
        task.initialize_episode(sim)
        while not task.should_stop(sim):
            st = task.before_step(sim)
            if st is None:
                break
            advance(sim, st)
            task.after_step(sim)
        return task.result(sim)
    finally:
        sim.task = prev


class Walk(Task):
    """Walk ``duration_s`` from where the simulation is, a row logged every ``log_every`` steps (``biped
    walk``; a stop, sim.stop_at_s, is the loop's own). A fall does not end it early: the loop stops at one."""

    def __init__(self, duration_s: float, log_every: int | None = None, progress=None):
        self.stretch = Stretch(duration_s, log_every=log_every, progress=progress)
        self.done = False

    def before_step(self, sim) -> Stretch | None:
        return None if self.done else self.stretch

    def after_step(self, sim) -> None:
        self.done = True

    def should_stop(self, sim) -> bool:
        return False
