"""A walk over the terrain's feature (the seesaw, a step, a slope, rough ground) as a task: ``Crossing``.

The terrain itself is the physics' (``robot.terrain``: the model built over it); what the episode does is a
walk, and what it gives back is where the robot got to relative to the feature (``TerrainSummary``: crossed
when CROSS_STEPS heel strikes of both feet landed beyond its end). ``judge`` is that verdict for any walk
(``WalkSimulation.terrain_record``: summary.json's terrain keys); the task also notes when the crossing
completed (``crossed_at_s``), which the logged rows alone do not say.
"""

from __future__ import annotations

from bipedcli.robot.terrain import CROSS_MARGIN_M, CROSS_STEPS, Terrain, TerrainSummary
from bipedcli.sim.records import Strike
from bipedcli.sim.task import Walk


def judge(sim) -> TerrainSummary:
    """Where the walk ``sim`` got to relative to its terrain's feature (the keys None on flat ground)."""
    return TerrainSummary.of(sim.cfg, sim.strikes, sim.physics.torso_x)


class Crossing(Walk):
    """Walk ``duration_s`` over the terrain (``Walk``'s stretch and logging: the same rows); the result is
    ``judge``'s verdict, and ``crossed_at_s`` the time of the heel strike that completed the crossing (None
    while not crossed, or on flat ground)."""

    def __init__(self, duration_s: float, log_every: int | None = None, progress=None):
        super().__init__(duration_s, log_every=log_every, progress=progress)
        self.crossed_at_s: float | None = None
        self._beyond: list[str] = []

    def initialize_episode(self, sim) -> None:
        feature = Terrain.of(sim.cfg.terrain).feature
        self._end = None if feature is None else feature[1] + CROSS_MARGIN_M

    def on_strike(self, sim, strike: Strike) -> None:
        if self._end is None or self.crossed_at_s is not None or strike.x_m <= self._end:
            return
        self._beyond.append(strike.leg)
        if set(self._beyond) == {"L", "R"} and len(self._beyond) >= CROSS_STEPS:
            self.crossed_at_s = strike.time_s

    def result(self, sim) -> TerrainSummary:
        return judge(sim)
