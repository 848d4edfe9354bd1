"""A walk over the terrain's feature (the seesaw, a step, a slope, rough ground) as a task: ``Crossing``.

The terrain itself is the physics' (``robot.terrain``: the model built over it); what the episode does is a
walk, and what it gives back is where the robot got to relative to the feature (``TerrainSummary``: crossed
when CROSS_STEPS heel strikes of both feet landed beyond its end). ``judge`` is that verdict for any walk
(``WalkSimulation.terrain_record``: summary.json's terrain keys); the task also notes when the crossing
completed (``crossed_at_s``), which the logged rows alone do not say.
"""

from __future__ import annotations

from bipedcli.robot.terrain import Terrain, TerrainSummary, crossing_strike
from bipedcli.sim.task import Walk


def judge(sim) -> TerrainSummary:
    """Where the walk ``sim`` got to relative to its terrain's feature (the keys None on flat ground)."""
    return TerrainSummary.of(sim.cfg, sim.strikes, sim.physics.torso_x)


class Crossing(Walk):
    """Walk ``duration_s`` over the terrain (``Walk``'s stretch and logging: the same rows); the result is
    ``judge``'s verdict, and ``crossed_at_s`` the time of the heel strike that completed the crossing
    (``robot.terrain.crossing_strike``; None when not crossed, or on flat ground)."""

    crossed_at_s: float | None = None

    def result(self, sim) -> TerrainSummary:
        feature = Terrain.of(sim.cfg.terrain).feature
        strike = crossing_strike(sim.strikes, feature[1]) if feature is not None else None
        self.crossed_at_s = strike.time_s if strike is not None else None
        return judge(sim)
