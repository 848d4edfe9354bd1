"""The heel-strike detector on its own: hysteresis, air time, refractory time, leading foot, periods."""

import math

import pytest

from bipedcli.settings.config import HeelStrikeConfig
from bipedcli.sim.loop import Detector

CFG = HeelStrikeConfig(on_threshold_n=1.0, off_threshold_n=0.2, min_air_s=0.05, refractory_s=0.12, must_lead=True)


class Feet:
    """Feed force samples (left, right) at 1 kHz with given foot positions; collect the strikes."""

    def __init__(self, cfg=CFG, accept=lambda leg, t: True):
        self.det = Detector(cfg)
        self.t = 0.0
        self.x = [0.0, 0.0]
        self.strikes = []
        self.accept = accept

    def on_strike(self, leg, t, x, period):
        if not self.accept(leg, t):
            return False
        self.strikes.append((leg, round(t, 6), x, None if period is None else round(period, 6)))
        return True

    def feed(self, f_l, f_r, duration=0.001):
        for _ in range(max(1, round(duration / 0.001))):
            self.det.update(self.t, (f_l, f_r), lambda leg: self.x[leg], self.on_strike)
            self.t += 0.001


def test_a_foot_never_lifted_gives_no_strike():
    f = Feet()
    f.feed(5.0, 5.0, 0.5)
    assert f.strikes == [] and f.det.contact == [True, True] and all(math.isnan(x) for x in f.det.off_time)


def test_hysteresis_between_the_thresholds_keeps_the_state():
    f = Feet()
    f.feed(0.5, 5.0, 0.1)  # 0.5 N: above off (0.2), still in contact
    assert f.det.contact[0] is True
    f.feed(0.1, 5.0, 0.1)  # below off: lifted
    assert f.det.contact[0] is False and f.det.off_time[0] == pytest.approx(0.1)
    f.feed(0.9, 5.0, 0.1)  # below on (1.0): still in the air
    assert f.det.contact[0] is False and f.strikes == []
    f.x = [0.1, 0.0]
    f.feed(1.5, 5.0)  # above on: touch-down, a strike
    assert f.det.contact[0] is True and [s[0] for s in f.strikes] == [0]


def test_a_strike_needs_the_air_time():
    f = Feet()
    f.x = [0.1, 0.0]
    f.feed(0.0, 5.0, 0.03)  # 30 ms in the air < min_air 50 ms
    f.feed(5.0, 5.0)
    assert f.strikes == [] and f.det.contact[0] is True
    f.feed(0.0, 5.0, 0.06)
    f.feed(5.0, 5.0)
    assert len(f.strikes) == 1


def test_only_the_leading_foot_counts():
    f = Feet()
    f.x = [-0.1, 0.0]  # the left foot lands behind the right one
    f.feed(0.0, 5.0, 0.1)
    f.feed(5.0, 5.0)
    assert f.strikes == []
    f2 = Feet(HeelStrikeConfig(**{**CFG.model_dump(), "must_lead": False}))
    f2.x = [-0.1, 0.0]
    f2.feed(0.0, 5.0, 0.1)
    f2.feed(5.0, 5.0)
    assert len(f2.strikes) == 1


def test_refractory_time_and_periods():
    f = Feet()
    f.feed(0.0, 0.0, 0.1)  # both feet in the air
    f.x = [0.1, 0.0]
    f.feed(5.0, 0.0)  # left strike at 0.100 s: no period (first)
    f.x = [0.0, 0.1]
    f.feed(5.0, 0.0, 0.05)
    f.feed(5.0, 5.0)  # right lands 51 ms later: within the refractory time, no strike
    assert [s[0] for s in f.strikes] == [0]
    f.feed(5.0, 0.0, 0.1)  # right lifts again
    f.feed(5.0, 5.0)  # and lands at 0.252 s: a strike, 152 ms after the left one
    f.feed(0.0, 5.0, 0.15)
    f.x = [0.2, 0.1]
    f.feed(5.0, 5.0)  # left again at 0.403 s
    legs = [s[0] for s in f.strikes]
    periods = [s[3] for s in f.strikes]
    assert legs == [0, 1, 0]
    assert periods[0] is None and periods[1] == pytest.approx(0.152) and periods[2] == pytest.approx(0.151)


def test_same_leg_twice_has_no_period_and_a_refused_strike_does_not_count():
    f = Feet(accept=lambda leg, t: t > 0.15)  # e.g. the first step's strikes before the lift
    f.x = [0.1, 0.0]
    f.feed(0.0, 5.0, 0.1)
    f.feed(5.0, 5.0)  # refused at 0.1 s: neither refractory nor a period reference
    assert f.strikes == [] and f.det.last_leg == -1
    f.feed(0.0, 5.0, 0.1)
    f.feed(5.0, 5.0)  # accepted at 0.201 s
    f.feed(0.0, 5.0, 0.2)
    f.feed(5.0, 5.0)  # the same leg again
    assert [s[0] for s in f.strikes] == [0, 0] and [s[3] for s in f.strikes] == [None, None]


def test_alternate_refuses_the_same_leg_twice_until_the_other_leg_strikes():
    """heel_strike.alternate (our assumption): a heel that bounces past the air and dead times is no second strike."""
    legs = {}
    for alternate in (False, True):
        f = Feet(HeelStrikeConfig(on_threshold_n=1.0, off_threshold_n=0.2, min_air_s=0.05, refractory_s=0.12,
                                  must_lead=False, alternate=alternate))
        f.feed(0.0, 0.0, 0.1)
        f.feed(5.0, 0.0, 0.2)  # left strikes at 0.1 s
        f.feed(0.0, 0.0, 0.1)  # and bounces: 0.1 s in the air
        f.feed(5.0, 0.0, 0.2)  # left again at 0.4 s
        f.feed(5.0, 5.0, 0.2)  # right at 0.6 s
        f.feed(0.0, 5.0, 0.1)
        f.feed(5.0, 5.0)  # left at 0.9 s
        legs[alternate] = [s[0] for s in f.strikes]
        if alternate:
            assert [s[3] for s in f.strikes][1:] == [pytest.approx(0.5), pytest.approx(0.3)]
    assert legs[False] == [0, 0, 1, 0] and legs[True] == [0, 1, 0]


def test_state_round_trip():
    f = Feet()
    f.feed(0.0, 5.0, 0.1)
    s = f.det.get_state()
    g = Detector(CFG)
    g.set_state(s)
    assert g.get_state() == s
