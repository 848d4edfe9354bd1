"""The recording checks (issue 9) and property tests of the demonstration readers."""

import re
import warnings

import numpy as np
import pytest
from conftest import BUNDLED_DEMO, gait_signals, planar_walker, write_csv
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bipedcli.core.period import estimate_period
from bipedcli.infra.errors import BipedError
from bipedcli.inputs.demonstration import load_demonstration, min_rate_hz
from bipedcli.inputs.learn import learn
from bipedcli.settings.config import Config, DemoConfig, PeriodConfig

SMALL = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def write_mot(path, t, hip, knee, in_degrees="yes"):
    header = ["Coordinates", "version=1", f"nRows={t.size}", "nColumns=3", f"inDegrees={in_degrees}", "endheader"]
    rows = ["time\thip_flexion_r\tknee_angle_r"] + [f"{a:.6g}\t{b:.6g}\t{-c:.6g}" for a, b, c in zip(t, hip, knee)]
    path.write_text("\n".join(header + rows) + "\n")
    return path


def refused(path, cfg=None, **kw) -> str:
    """The one-line message of the BipedError loading ``path`` raises; no warning may escape."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(BipedError) as exc:
            load_demonstration(path, cfg or DemoConfig(), **kw)
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


def period_of(path, **kw):
    cfg = Config()
    return learn(cfg, load_demonstration(path, cfg.demo, **kw)).summary["period_s"]


# --------------------------------------------------------------------------- holes in time
def test_hole_in_the_time_column_is_refused_like_a_nan_gap(tmp_path):
    t, hip, knee = gait_signals(1.1, 20.0)
    keep = (t < 7.0) | (t >= 12.0)
    msg = refused(write_csv(tmp_path / "hole.csv", t[keep], hip[keep], knee[keep]))
    assert re.search(r"jumps from 6\.99 s to 12 s, a gap of 5\.01 s: too long to fill \(demo\.max_gap_s = 0\.1\)", msg)


@pytest.mark.slow
def test_short_hole_in_time_is_bridged_like_a_short_nan_gap(tmp_path):
    t, hip, knee = gait_signals(1.1, 8.0)
    keep = np.ones(t.size, bool)
    keep[300:305] = False  # 60 ms between two samples, under demo.max_gap_s
    p = write_csv(tmp_path / "short.csv", t[keep], hip[keep], knee[keep])
    assert abs(period_of(p) - 1.1) / 1.1 < 0.005
    assert "too long to fill" in refused(p, DemoConfig(max_gap_s=0.05))


# --------------------------------------------------------------------------- sampling rate
def test_rate_too_low_for_the_period_band_is_refused(tmp_path):
    t, hip, knee = gait_signals(1.1, 20.0, rate=5.0)
    msg = refused(write_csv(tmp_path / "r5.csv", t, hip, knee))
    assert re.search(r"sampled at 5 Hz, too slow: the period band needs at least 50 Hz .*min_period_s = 0\.4 s", msg)


def test_rate_rule_follows_the_period_band(tmp_path):
    t, hip, knee = gait_signals(1.1, 12.0, rate=30.0)
    p = write_csv(tmp_path / "r30.csv", t, hip, knee)
    assert "too slow" in refused(p)
    assert min_rate_hz(0.8) <= 30
    assert abs(period_of(p, min_period_s=0.8) - 1.1) / 1.1 < 0.01  # accepted when slow gaits only are sought
    assert "demo.resample_hz = 10 Hz is too slow" in refused(write_csv(tmp_path / "ok.csv", *gait_signals(1.1, 8.0)),
                                                               DemoConfig(resample_hz=10))


# --------------------------------------------------------------------------- units
def test_degrees_stated_as_radians_are_refused_with_a_units_hint(tmp_path):
    t, hip, knee = gait_signals(1.1, 8.0)
    cfg = DemoConfig(csv={"time_column": "time_s", "hip_column": "hip_flexion_deg",
                          "knee_column": "knee_flexion_deg", "units": "rad"})
    msg = refused(write_csv(tmp_path / "deg.csv", t, hip, knee), cfg)
    assert re.search(r"'hip_flexion_deg' reaches 3\d\.\d* but its units are radians.*demo\.csv\.units=deg", msg)
    mot = refused(write_mot(tmp_path / "deg.mot", t, hip, knee, in_degrees="no"))
    assert "not a joint angle in radians" in mot and "inDegrees=no" in mot
    # inside +-2 pi but spanning more than 3 rad: still no joint angle in radians
    span = refused(write_mot(tmp_path / "wide.mot", t, hip / 12.0, knee / 24.0, in_degrees="no"))
    assert re.search(r"'hip_flexion_r' spans 3\.\d+ rad \(\d+\.?\d* deg\), more than 3 rad", span)
    # the same file stated in degrees is read, a radian file stated in radians too
    assert load_demonstration(write_mot(tmp_path / "ok.mot", t, hip, knee), DemoConfig()).format == "mot"
    rad = write_mot(tmp_path / "rad.mot", t, np.deg2rad(hip), np.deg2rad(knee), in_degrees="no")
    np.testing.assert_allclose(load_demonstration(rad, DemoConfig(lowpass_hz=None)).hip, np.deg2rad(hip), atol=1e-5)


def test_huge_angle_values_are_refused_without_numpy_warnings(tmp_path):
    t, hip, knee = gait_signals(1.1, 8.0)
    hip = np.deg2rad(hip)
    hip[[100, 200]] = [1e300, -1e300]
    msg = refused(write_mot(tmp_path / "big.mot", t, hip, np.deg2rad(knee), in_degrees="no"))
    assert "reaches 1e+300 but its units are radians" in msg


def test_times_in_milliseconds_are_recognised(tmp_path):
    t, hip, knee = gait_signals(1.1, 8.0)
    msg = refused(write_csv(tmp_path / "ms.csv", 1000 * t, hip, knee))
    assert "looks like milliseconds" in msg and "steps by 10 per sample" in msg
    assert "recording too short" not in msg


def test_huge_time_value_is_refused_without_numpy_warnings(tmp_path):
    t, hip, knee = gait_signals(1.1, 8.0)
    for row in (400, t.size - 1):
        tt = t.copy()
        tt[row] = 1e300
        msg = refused(write_csv(tmp_path / "big.csv", tt, hip, knee))
        assert f"the time column is 1e+300 at data row {row + 1}: not a time in seconds" in msg


@pytest.mark.parametrize("value", ["inf", "-inf", "1e400"])
def test_infinite_values_are_refused(tmp_path, value):
    t, hip, knee = gait_signals(1.1, 8.0)
    rows = ["time_s,hip_flexion_deg,knee_flexion_deg"] + [f"{a},{b},{c}" for a, b, c in zip(t, hip, knee)]
    rows[101] = f"{t[100]},{value},{knee[100]}"
    p = tmp_path / "inf.csv"
    p.write_text("\n".join(rows) + "\n")
    assert "'hip_flexion_deg' is infinite at data row 101" in refused(p)


def test_numbers_in_messages_have_four_significant_digits(tmp_path):
    t, hip, knee = gait_signals(1.1, 8.0)
    t = t + 123456.789123456
    t[300] = t[299]
    msg = refused(write_csv(tmp_path / "long.csv", t, hip, knee)).split(": ", 1)[1]
    assert "1.235e+05 s after 1.235e+05 s" in msg
    assert not re.search(r"\d\.\d{5,}", msg)
    t, hip, knee = gait_signals(1.1, 8.0)
    t = t + 123456.789123456
    hip[100:140] = np.nan
    rows = ["time_s,hip_flexion_deg,knee_flexion_deg"] + [f"{a},{b},{c}" for a, b, c in zip(t, hip, knee)]
    (tmp_path / "gap.csv").write_text("\n".join(rows).replace("nan", "") + "\n")
    gap = refused(tmp_path / "gap.csv").split(": ", 1)[1]
    assert re.search(r"gap of 40 missing samples \(0\.41 s\) at t = 1\.235e\+05 s", gap)


# --------------------------------------------------------------------------- property tests
@pytest.mark.slow
@SMALL
@given(period=st.floats(0.6, 1.6), rate=st.sampled_from([50.0, 60.0, 100.0, 120.0]),
       cycles=st.floats(3.5, 6.0), phase=st.floats(0, 2 * np.pi), offset=st.floats(-20, 20), t0=st.floats(0, 1e4))
def test_random_valid_csv_round_trips(tmp_path_factory, period, rate, cycles, phase, offset, t0):
    t, hip, knee = gait_signals(period, cycles * period, rate=rate, phase0=phase)
    p = write_csv(tmp_path_factory.mktemp("csv") / "d.csv", t + t0, hip + offset, knee)
    demo = load_demonstration(p, DemoConfig(lowpass_hz=None))
    assert demo.t[0] == 0 and abs(demo.rate_hz - rate) / rate < 1e-3
    assert np.max(np.abs(np.rad2deg(demo.hip) - (hip + offset))) < 0.05  # resampled, 5 decimals in the file
    est = estimate_period(demo.t, [demo.hip, demo.knee], PeriodConfig())
    assert abs(est.period_s - period) / period < 0.005


@SMALL
@given(period=st.floats(0.7, 1.6), rate=st.sampled_from([60.0, 100.0, 150.0]), lean=st.floats(-10, 15),
       speed=st.floats(0.0, 2.0))
def test_random_valid_marker_table_round_trips(tmp_path_factory, period, rate, lean, speed):
    t, hip, knee = gait_signals(period, 4.0 * period, rate=rate)
    pos = planar_walker(t, hip, knee, speed=speed, trunk_lean_deg=lean)
    cols = ["TimeStamp"] + [f"{m}.Pos{a}" for m in pos for a in "XY"]
    rows = ["% " + "\t".join(cols)]
    for i, ti in enumerate(t):
        rows.append("\t".join([f"{ti:.6f}"] + [f"{pos[m][i, j]:.7f}" for m in pos for j in (0, 1)]))
    p = tmp_path_factory.mktemp("mk") / "walk.txt"
    p.write_text("\n".join(rows) + "\n")
    demo = load_demonstration(p, DemoConfig(lowpass_hz=None))
    assert demo.format == "markers" and demo.vertical_force is None
    assert np.max(np.abs(np.rad2deg(demo.hip) - hip)) < 0.01
    assert np.max(np.abs(np.rad2deg(demo.knee) - knee)) < 0.01
    assert np.max(np.abs(demo.heel_forward - (pos["RHEE"][:, 0] - pos["RGTRO"][:, 0]))) < 1e-5


def _load_garbage(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            load_demonstration(path, DemoConfig())
        except BipedError as exc:
            assert "\n" not in str(exc)


@SMALL
@given(text=st.text(st.characters(blacklist_categories=("Cs",)), max_size=400), suffix=st.sampled_from([".csv", ".mot", ".txt", ".sto", ".dat"]))
def test_random_text_gives_biped_error_never_another_exception(tmp_path_factory, text, suffix):
    p = tmp_path_factory.mktemp("g") / f"garbage{suffix}"
    p.write_text(text, encoding="utf-8")
    _load_garbage(p)


@SMALL
@given(raw=st.binary(max_size=600), suffix=st.sampled_from([".csv", ".mot", ".txt", ".c3d"]))
def test_random_bytes_give_biped_error_never_another_exception(tmp_path_factory, raw, suffix):
    p = tmp_path_factory.mktemp("b") / f"garbage{suffix}"
    p.write_bytes(raw)
    _load_garbage(p)


TOKENS = ["", "nan", "NaN", "inf", "-inf", "1e300", "-1e300", "1e-300", "abc", "0x1F", "1,2", " ", "--", "1e400",
          "0", "-0", "9" * 40]


@SMALL
@given(data=st.data(), kind=st.sampled_from(["csv", "mot", "markers"]))
def test_valid_tables_with_random_bad_cells_never_crash(tmp_path_factory, data, kind):
    d = tmp_path_factory.mktemp("cells")
    t, hip, knee = gait_signals(1.1, 6.0)
    src = {"csv": lambda: write_csv(d / "x.csv", t, hip, knee), "mot": lambda: write_mot(d / "x.mot", t, hip, knee),
           "markers": lambda: BUNDLED_DEMO}[kind]()
    lines = src.read_text().splitlines()
    first = 6 if kind == "mot" else 1
    for _ in range(data.draw(st.integers(1, 6))):
        i = data.draw(st.integers(first, len(lines) - 1))
        sep = "\t" if "\t" in lines[i] else ","
        cells = lines[i].split(sep)
        j = data.draw(st.integers(0, len(cells) - 1))
        cells[j] = data.draw(st.sampled_from(TOKENS))
        lines[i] = sep.join(cells)
    p = d / ("mutated" + src.suffix)  # never next to the bundled demo
    p.write_text("\n".join(lines) + "\n")
    _load_garbage(p)
