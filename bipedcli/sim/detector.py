"""Heel strikes: the detector on the feet's touch forces (hysteresis, air time, refractory time, leading foot)
and the strike record (sim/loop.py's, and its C kernel's ``detect``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from bipedcli.settings.config import HeelStrikeConfig


@dataclass
class Strike:
    time_s: float
    leg: str
    step_period_s: float | None
    omega_after: float
    phi_ref_before: float
    x_m: float


@dataclass
class Detector:
    """Heel strike from touch force: hysteresis, air time, refractory time, leading foot.

    ``off_time`` is NaN for a foot never seen off the ground (no strike before it lifts).
    """

    cfg: HeelStrikeConfig
    contact: list = field(default_factory=lambda: [True, True])
    off_time: list = field(default_factory=lambda: [math.nan, math.nan])
    last_time: float = -1e9
    last_leg: int = -1

    def update(self, t: float, force: tuple[float, float], foot_x, on_strike) -> None:
        """One sample of both feet's touch force at time t.

        ``foot_x(leg)``: the foot's forward position. A confirmed strike calls
        ``on_strike(leg, t, x, period)`` (period: since the other leg's strike, or None);
        if it returns True the strike counts (for the refractory time and the next period).
        """
        hs = self.cfg
        for leg in (0, 1):
            f = force[leg]
            if self.contact[leg]:
                if f < hs.off_threshold_n:
                    self.contact[leg] = False
                    self.off_time[leg] = t
            elif f > hs.on_threshold_n:
                self.contact[leg] = True
                if t - self.off_time[leg] >= hs.min_air_s and t - self.last_time >= hs.refractory_s:
                    x = foot_x(leg)
                    if (not hs.must_lead or x > foot_x(1 - leg)) and not (hs.alternate and self.last_leg == leg):
                        period = t - self.last_time if self.last_leg >= 0 and self.last_leg != leg else None
                        if on_strike(leg, t, x, period):
                            self.last_time, self.last_leg = t, leg

    def get_state(self) -> tuple:
        return list(self.contact), list(self.off_time), self.last_time, self.last_leg

    def set_state(self, s: tuple) -> None:
        c, o, self.last_time, self.last_leg = s
        self.contact, self.off_time = list(c), list(o)
