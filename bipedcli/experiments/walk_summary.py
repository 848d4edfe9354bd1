"""A walk's summary as a typed record: ``WalkSummary``, written to summary.json by ``to_dict``.

The keys and their order are summary.json's: the walk's own (``WalkSummary``'s fields, the assumptions
last), the joint-limit warnings (only when there are any), the terrain's (``robot.terrain.TerrainSummary``)
and, with a stop (sim.stop_at_s), the stop's (``sim.records.StopSummary``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from bipedcli.robot.terrain import TerrainSummary
from bipedcli.settings.assumptions import sections_of, summary
from bipedcli.settings.config import Config
from bipedcli.sim.loop import WalkSimulation
from bipedcli.sim.records import StopSummary

LAST_STEPS = 20  # the step period, its spread and omega's drift: over the last LAST_STEPS heel strikes


def assumptions(cfg: Config) -> dict:
    """Where the paper is silent: what this run assumed, ``{key: {"value": v, "assumption": why}}``
    (read from the config actually used; the texts are the config fields' metadata, see
    ``bipedcli.settings.assumptions``). The sweep section is not a walk's."""

    return summary(cfg, sections_of("walk"))


@dataclass
class WalkSummary:
    """How a walk went (summary.json): a fall, the CPG's start, the heel strikes' period and its entrainment
    to pi / omega, speed and distance, what it cost, the condition and the assumptions."""

    fell: bool
    fall_time_s: float | None
    fall_reason: str | None
    sim_time_s: float
    cpg_start_s: float | None
    n_steps: int
    step_period_s: float | None
    step_period_cv: float | None
    omega_final_rad_s: float
    pi_over_omega_s: float
    omega_change_last_steps: float | None  # relative change of omega over the last 20 steps: ~0 once converged
    entrainment_error: float | None
    mean_speed_m_s: float
    distance_m: float
    wall_time_s: float
    sim_steps_per_s: float | None
    phase_reset: bool
    adaptation: bool
    adaptation_gain: float
    seed: int
    assumptions: dict
    joint_limit_warnings: list[str] = field(default_factory=list)  # robot/limits.py: the trajectory beyond a range
    terrain: TerrainSummary | None = None
    stop: StopSummary | None = None

    @classmethod
    def of(cls, cfg: Config, sim: WalkSimulation, wall: float) -> "WalkSummary":
        """The summary of a finished (or stopped) walk ``sim``; ``wall``: wall-clock seconds it took."""
        periods = sim.step_periods()
        last = periods[-LAST_STEPS:]
        step_period = float(last.mean()) if last.size else None
        cv = float(last.std() / last.mean()) if last.size >= 2 else None
        omega = sim.ctrl.omega_ref
        omegas = [st.omega_after for st in sim.strikes]
        drift = (omegas[-1] - omegas[-LAST_STEPS - 1]) / omegas[-1] if len(omegas) > LAST_STEPS else None
        sim_steps = int(round(sim.time / sim.dt))
        return cls(
            fell=sim.fell, fall_time_s=sim.fall_time, fall_reason=sim.fall_reason or None, sim_time_s=sim.time,
            cpg_start_s=sim.t_cpg, n_steps=len(sim.strikes), step_period_s=step_period, step_period_cv=cv,
            omega_final_rad_s=omega, pi_over_omega_s=math.pi / omega, omega_change_last_steps=drift,
            entrainment_error=(abs(math.pi / omega - step_period) / step_period) if step_period else None,
            mean_speed_m_s=sim.forward_speed(), distance_m=sim.physics.torso_x - (sim.x_cpg or 0.0),
            wall_time_s=wall, sim_steps_per_s=sim_steps / wall if wall > 0 else None,
            phase_reset=cfg.cpg.phase_reset, adaptation=cfg.cpg.adaptation,
            adaptation_gain=cfg.cpg.adaptation_gain, seed=cfg.seed, assumptions=assumptions(cfg),
            joint_limit_warnings=list(sim.limit_warnings), terrain=sim.terrain_record(), stop=sim.stop_record())

    def to_dict(self) -> dict:
        """summary.json's dict, in its order (the warnings only when there are any, the stop's keys only
        with a stop)."""
        out = {name: getattr(self, name) for name in _OWN}
        if self.joint_limit_warnings:
            out["joint_limit_warnings"] = list(self.joint_limit_warnings)
        if self.terrain is not None:
            out.update(self.terrain.to_dict())
        if self.stop is not None:
            out.update(self.stop.to_dict())
        return out


#: the walk's own keys, in summary.json's order (the warnings, the terrain's and the stop's follow them)
_OWN = tuple(f.name for f in fields(WalkSummary) if f.name not in ("joint_limit_warnings", "terrain", "stop"))
