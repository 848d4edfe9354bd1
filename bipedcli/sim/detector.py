"""Heel strikes: the detector on the feet's touch forces (hysteresis, air time, refractory time, leading foot)
and the strike record (sim/loop.py's, and its C kernel's ``detect``)."""

from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass

from bipedcli.settings.config import HeelStrikeConfig


@dataclass
class Strike:
    time_s: float
    leg: str
    step_period_s: float | None
    omega_after: float
    phi_ref_before: float
    x_m: float


class DetectorState(ctypes.Structure):
    """The detector's state as one C structure (the C kernel's DetState, read and written in place).
    Equal when bit-equal; ``copy`` is a snapshot."""

    _fields_ = [("contact", ctypes.c_long * 2), ("off_time", ctypes.c_double * 2), ("last_time", ctypes.c_double),
                ("last_leg", ctypes.c_long)]

    def __eq__(self, other) -> bool:
        return type(other) is type(self) and bytes(self) == bytes(other)

    __hash__ = None

    def copy(self) -> "DetectorState":
        return type(self).from_buffer_copy(self)

    def __reduce__(self):  # pickled (a snapshot sent to a worker) as its bytes
        return DetectorState.from_buffer_copy, (bytes(self),)


class Detector:
    """Heel strike from touch force: hysteresis, air time, refractory time, leading foot.

    Its state is ``state`` (a ``DetectorState``, shared with the C kernel): ``contact`` (both feet on
    the ground at first), ``off_time`` (NaN for a foot never seen off the ground: no strike before it
    lifts), ``last_time`` and ``last_leg`` of the last strike.
    """

    def __init__(self, cfg: HeelStrikeConfig):
        self.cfg = cfg
        self.state = DetectorState((1, 1), (math.nan, math.nan), -1e9, -1)

    @property
    def contact(self) -> list[bool]:
        return [bool(c) for c in self.state.contact]

    @contact.setter
    def contact(self, values) -> None:
        self.state.contact[:] = [int(bool(v)) for v in values]

    @property
    def off_time(self) -> list[float]:
        return self.state.off_time[:]

    @off_time.setter
    def off_time(self, values) -> None:
        self.state.off_time[:] = [float(v) for v in values]

    @property
    def last_time(self) -> float:
        return self.state.last_time

    @last_time.setter
    def last_time(self, value: float) -> None:
        self.state.last_time = value

    @property
    def last_leg(self) -> int:
        return self.state.last_leg

    @last_leg.setter
    def last_leg(self, value: int) -> None:
        self.state.last_leg = value

    def update(self, t: float, force: tuple[float, float], foot_x, on_strike) -> None:
        """One sample of both feet's touch force at time t.

        ``foot_x(leg)``: the foot's forward position. A confirmed strike calls
        ``on_strike(leg, t, x, period)`` (period: since the other leg's strike, or None);
        if it returns True the strike counts (for the refractory time and the next period).
        """
        hs, S = self.cfg, self.state
        contact, off_time = S.contact, S.off_time
        for leg in (0, 1):
            f = force[leg]
            if contact[leg]:
                if f < hs.off_threshold_n:
                    contact[leg] = 0
                    off_time[leg] = t
            elif f > hs.on_threshold_n:
                contact[leg] = 1
                if t - off_time[leg] >= hs.min_air_s and t - S.last_time >= hs.refractory_s:
                    x = foot_x(leg)
                    if (not hs.must_lead or x > foot_x(1 - leg)) and not (hs.alternate and self.last_leg == leg):
                        period = t - S.last_time if S.last_leg >= 0 and S.last_leg != leg else None
                        if on_strike(leg, t, x, period):
                            S.last_time, S.last_leg = t, leg

    def get_state(self) -> DetectorState:
        """A copy of the state buffer (a snapshot)."""
        return self.state.copy()

    def set_state(self, s: DetectorState) -> None:
        """The state buffer set to the snapshot ``s`` (in place: the kernel keeps pointing at it)."""
        ctypes.memmove(ctypes.addressof(self.state), ctypes.addressof(s), ctypes.sizeof(self.state))
