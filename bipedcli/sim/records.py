"""Typed records of the closed loop: a push, a trial's condition, a heel strike, how a stop went.

``Push`` is what ``WalkSimulation.push`` holds (a named tuple: the C kernel's boundary unpacks it as the
(start, end, force) triple it always was). ``TrialCondition`` names the sweep's two conditions
(``sweep.conditions``: "phase_reset", "no_phase_reset") and puts one on a controller. ``StopSummary`` is
summary.json's stop keys (``WalkSimulation.stop_record``); ``to_dict`` gives them in today's order.
``Strike`` (one confirmed heel strike) is the detector's (``sim/detector.py``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import NamedTuple

from bipedcli.sim.detector import Strike

__all__ = ["NO_PUSH", "CONDITIONS", "WITH_RESET", "WITHOUT_RESET", "Push", "StopSummary", "Strike", "TrialCondition",
           "condition_name", "resets"]


class Push(NamedTuple):
    """A horizontal force on the torso (N, + forward) while start_s <= t < end_s; end_s 0: none."""

    start_s: float
    end_s: float
    force_n: float

    @classmethod
    def starting(cls, t0: float, duration_s: float, force_n: float) -> "Push":
        return cls(t0, t0 + duration_s, force_n)


NO_PUSH = Push(0.0, 0.0, 0.0)


@dataclass(frozen=True)
class TrialCondition:
    """A trial's condition: "phase_reset" (phase resetting, eq 17-18, and frequency adaptation, eq 19, on)
    or "no_phase_reset" (both off)."""

    name: str
    phase_reset: bool
    adaptation: bool

    @classmethod
    def named(cls, name: str) -> "TrialCondition":
        if name not in CONDITIONS:
            raise ValueError(f"a condition is one of {CONDITIONS}, not {name!r}")
        on = name == "phase_reset"
        return cls(name, on, on)

    def apply(self, ctrl) -> None:
        """Put this condition on a controller (``core.controller.CPGController``)."""
        ctrl.phase_reset = self.phase_reset
        ctrl.adaptation = self.adaptation


CONDITIONS = WITH_RESET, WITHOUT_RESET = ("phase_reset", "no_phase_reset")


def condition_name(phase_reset: bool) -> str:
    """The condition's name (a table's ``phase_reset`` column: True -> "phase_reset")."""
    return WITH_RESET if phase_reset else WITHOUT_RESET


def resets(name: str) -> bool:
    """Does the condition ``name`` reset the phase? (ValueError for a name that is not a condition)"""
    return TrialCondition.named(name).phase_reset


@dataclass
class StopSummary:
    """How a stop (sim.stop_at_s) went: summary.json's stop keys (see ``WalkSimulation.stop_record``)."""

    stop_at_s: float
    stop_strike_s: float | None
    stop_strike_leg: str | None
    stopped: bool = False
    stopping_time_s: float | None = None
    stopping_distance_m: float | None = None
    final_speed_m_s: float | None = None

    def to_dict(self) -> dict:
        return asdict(self)
