"""C3D input (issue 8, item 3): points by marker name, units, sagittal axes, gaps, force channel, events."""

import json
import warnings

import numpy as np
import pandas as pd
import pytest
from conftest import BUNDLED_DEMO, gait_signals, lab_points, planar_walker, write_c3d
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.infra.errors import BipedError
from bipedcli.inputs.demonstration import detect_format, load_demonstration
from bipedcli.inputs.learn import learn
from bipedcli.settings.config import Config, DemoConfig

runner = CliRunner()
MARKERS = ["RSHO", "RGTRO", "RLEK", "RLM", "RHEE", "RMT5"]


def demo_cfg(**c3d) -> DemoConfig:
    cfg = DemoConfig(lowpass_hz=None)
    cfg.c3d = cfg.c3d.model_copy(update=c3d)
    return cfg


def walker_c3d(path, forward="x", up="z", units="mm", period=1.1, duration=8.0, rate=100.0, **kw):
    """A synthetic walker's C3D file and the hip and knee angles (deg) it was made from."""
    t, hip, knee = gait_signals(period, duration, rate=rate)
    names, xyz = lab_points(planar_walker(t, hip, knee), forward, up, scale=1000.0 if units == "mm" else 1.0)
    return write_c3d(path, names, xyz, rate, units, **kw), t, hip, knee


def bundled_as_c3d(path, analog_rate=1000.0, force_label="Fz2"):
    """The bundled Moore et al. recording (X forward, Y up, m, 100 Hz) as a lab C3D file: mm, lab X
    lateral, lab Y = -forward, lab Z = up, NaN samples invalid, the force plate as analog channels at
    ``analog_rate`` reported as -F (the reaction on the plate), time kept (first frame 701 = 7.00 s)."""
    header = BUNDLED_DEMO.read_text().splitlines()[0].lstrip("%").split()
    df = pd.read_csv(BUNDLED_DEMO, sep=r"\s+", skiprows=1, header=None, names=header)
    t = df["TimeStamp"].to_numpy()
    rate = 100.0
    xyz = np.zeros((t.size, len(MARKERS), 3))
    for j, name in enumerate(MARKERS):
        xyz[:, j, 0] = 140.0 + 10 * j
        xyz[:, j, 1] = -1000.0 * df[name + ".PosX"].to_numpy()
        xyz[:, j, 2] = 1000.0 * df[name + ".PosY"].to_numpy()
    per = int(analog_rate / rate)
    ta = t[0] + np.arange(t.size * per) / analog_rate
    analog = np.array([np.interp(ta, t, -df[c].to_numpy()) for c in ("FP2.ForX", "FP2.ForY", "FP2.MomZ")])
    first = int(round(t[0] * rate)) + 1
    write_c3d(path, MARKERS, xyz, rate, "mm", analog_labels=["Fx2", force_label, "Mz2"], analog=analog,
              analog_rate=analog_rate, first_frame=first)
    return path, int(np.isnan(xyz[..., 1]).sum())


# --------------------------------------------------------------------------- the acceptance case
@pytest.fixture(scope="module")
def bundled_txt_summary(tmp_path_factory):
    """summary.json of `biped learn` on the bundled text recording, once for the module."""
    a = tmp_path_factory.mktemp("txt") / "txt"
    res = runner.invoke(app, ["learn", "--demo", str(BUNDLED_DEMO), "--out", str(a)])
    assert res.exit_code == 0, res.output
    return json.loads((a / "summary.json").read_text())


@pytest.mark.slow
@pytest.mark.parametrize("analog_rate", [1000.0, 200.0])
def test_bundled_recording_as_c3d_learns_the_same_period(tmp_path, analog_rate, bundled_txt_summary):
    path, n_invalid = bundled_as_c3d(tmp_path / "moore.c3d", analog_rate)
    assert n_invalid > 0  # the recording's NaN samples are invalid points in the C3D file
    b = tmp_path / "c3d"
    res = runner.invoke(app, ["learn", "--demo", str(path), "--out", str(b), "--set", "demo.c3d.forward_axis=-y",
                              "--set", "demo.c3d.vertical_force=Fz2"])
    assert res.exit_code == 0, res.output
    s_txt, s_c3d = bundled_txt_summary, json.loads((b / "summary.json").read_text())
    assert s_c3d["demo"]["format"] == "c3d"
    assert abs(s_c3d["period_s"] - s_txt["period_s"]) / s_txt["period_s"] < 0.005
    # the same heel strikes, from the (sign-normalised, resampled) force channel
    assert s_txt["heel_strike_source"] == s_c3d["heel_strike_source"] == "force"
    assert len(s_c3d["heel_strikes_s"]) == len(s_txt["heel_strikes_s"])
    assert np.max(np.abs(np.subtract(s_c3d["heel_strikes_s"], s_txt["heel_strikes_s"]))) < 0.003


def test_bundled_recording_as_c3d_gives_the_marker_readers_angles(tmp_path):
    """Both marker formats share the segment-angle maths: same angles from the same markers."""
    path, _ = bundled_as_c3d(tmp_path / "moore.c3d")
    txt = load_demonstration(BUNDLED_DEMO, DemoConfig())
    c3d = load_demonstration(path, DemoConfig(c3d={"forward_axis": "-y", "vertical_force": "Fz2"}))
    assert c3d.t.size == txt.t.size
    assert np.max(np.abs(c3d.hip - txt.hip)) < 1e-4 and np.max(np.abs(c3d.knee - txt.knee)) < 1e-4
    assert np.max(np.abs(c3d.heel_forward - txt.heel_forward)) < 1e-5  # metres, from mm
    assert np.corrcoef(c3d.vertical_force, txt.vertical_force)[0, 1] > 0.999  # positive although stored as -F


# --------------------------------------------------------------------------- format, names, units
def test_auto_picks_c3d_from_the_extension_or_the_header_never_as_text(tmp_path):
    path, *_ = walker_c3d(tmp_path / "walk.c3d")
    assert detect_format(path, DemoConfig()) == "c3d"
    other = tmp_path / "walk.dat"
    other.write_bytes(path.read_bytes())
    assert detect_format(other, DemoConfig()) == "c3d"
    assert load_demonstration(other, DemoConfig()).format == "c3d"
    text = tmp_path / "fake.c3d"
    text.write_text("time_s,hip,knee\n0,1,2\n")
    with pytest.raises(BipedError, match="not a readable C3D file"):
        load_demonstration(text, DemoConfig())


@pytest.mark.slow
def test_walker_round_trips_to_its_angles_and_period(tmp_path):
    path, t, hip, knee = walker_c3d(tmp_path / "walk.c3d", period=1.07)
    demo = load_demonstration(path, demo_cfg())
    assert np.max(np.abs(np.rad2deg(demo.hip) - hip)) < 0.01
    assert np.max(np.abs(np.rad2deg(demo.knee) - knee)) < 0.01
    res = learn(Config(), demo)
    assert abs(res.summary["period_s"] - 1.07) / 1.07 < 0.005
    assert res.summary["heel_strike_source"] == "heel_marker"  # no force, no events: the heel marker


def test_missing_marker_names_it_and_lists_the_labels(tmp_path):
    t, hip, knee = gait_signals(1.1, 6.0)
    sag = planar_walker(t, hip, knee)
    del sag["RLEK"]
    names, xyz = lab_points(sag)
    path = write_c3d(tmp_path / "w.c3d", names, xyz, 100.0)
    with pytest.raises(BipedError, match=r"no point 'RLEK' \(demo.markers.knee\).*RSHO, RGTRO, RLM, RHEE") as exc:
        load_demonstration(path, DemoConfig())
    assert "\n" not in str(exc.value)
    res = runner.invoke(app, ["learn", "--demo", str(path), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and len(res.output.strip().splitlines()) == 1 and "RLEK" in res.output


def test_missing_marker_among_many_labels_lists_the_first_few(tmp_path):
    t, hip, knee = gait_signals(1.1, 6.0)
    sag = planar_walker(t, hip, knee)
    sag.pop("RSHO")
    sag.update({f"EXTRA{i}": sag["RLM"] for i in range(20)})
    names, xyz = lab_points(sag)
    path = write_c3d(tmp_path / "w.c3d", names, xyz, 100.0)
    with pytest.raises(BipedError, match=r"no point 'RSHO' \(demo.markers.trunk\).*, \.\.\. \(24 in all\)"):
        load_demonstration(path, DemoConfig())


def test_labels_are_stripped_and_subject_prefixes_accepted(tmp_path):
    t, hip, knee = gait_signals(1.1, 6.0)
    sag = planar_walker(t, hip, knee)
    names, xyz = lab_points(sag)
    path = write_c3d(tmp_path / "w.c3d", [f"  Sub01:{n} " for n in names], xyz, 100.0)
    demo = load_demonstration(path, demo_cfg())
    assert np.max(np.abs(np.rad2deg(demo.knee) - knee)) < 0.01


def test_missing_force_channel_names_it_and_lists_the_channels(tmp_path):
    n = 600
    path, *_ = walker_c3d(tmp_path / "w.c3d", duration=6.0, analog_labels=["Fx1", "Fz1"],
                          analog=np.zeros((2, n)), analog_rate=100.0)
    with pytest.raises(BipedError, match=r"no analog channel 'Fz2' \(demo.c3d.vertical_force\).*Fx1, Fz1"):
        load_demonstration(path, demo_cfg(vertical_force="Fz2"))
    bare, *_ = walker_c3d(tmp_path / "bare.c3d", duration=6.0)
    with pytest.raises(BipedError, match="no analog channel 'Fz2'.*has no analog channels"):
        load_demonstration(bare, demo_cfg(vertical_force="Fz2"))


def test_metres_and_millimetres_give_the_same_recording(tmp_path):
    mm, *_ = walker_c3d(tmp_path / "mm.c3d", units="mm")
    m, *_ = walker_c3d(tmp_path / "m.c3d", units="m")
    a, b = load_demonstration(mm, demo_cfg()), load_demonstration(m, demo_cfg())
    assert np.max(np.abs(a.hip - b.hip)) < 1e-5 and np.max(np.abs(a.knee - b.knee)) < 1e-5
    # the heel channel is in metres either way: at most about a leg length ahead of the hip
    assert 0.1 < np.max(np.abs(a.heel_forward)) < 1.0
    assert np.max(np.abs(a.heel_forward - b.heel_forward)) < 1e-5  # float32 in the file: 10 um


def test_other_length_units_are_refused(tmp_path):
    path, *_ = walker_c3d(tmp_path / "cm.c3d", units="cm")
    with pytest.raises(BipedError, match="POINT:UNITS is 'cm'; only mm or m"):
        load_demonstration(path, DemoConfig())


# --------------------------------------------------------------------------- gaps
def _with_invalid(tmp_path, frames, marker="RLEK"):
    t, hip, knee = gait_signals(1.1, 8.0)
    names, xyz = lab_points(planar_walker(t, hip, knee))
    res = np.ones(xyz.shape[:2])
    res[frames, names.index(marker)] = -1.0
    return write_c3d(tmp_path / "gap.c3d", names, xyz, 100.0, residual=res), hip, knee


def test_short_run_of_invalid_points_is_filled(tmp_path):
    frames = np.arange(300, 306)
    path, hip, knee = _with_invalid(tmp_path, frames)
    demo = load_demonstration(path, demo_cfg())
    assert np.all(np.isfinite(demo.knee))
    err = np.abs(np.rad2deg(demo.knee) - knee)
    assert err[frames].max() < 3.0 and np.delete(err, frames).max() < 0.01  # linear over 70 ms


def test_long_run_of_invalid_points_is_refused(tmp_path):
    path, *_ = _with_invalid(tmp_path, np.arange(300, 330))
    with pytest.raises(BipedError, match=r"gap of 30 missing samples .* too long to fill \(demo.max_gap_s = 0.1\)"):
        load_demonstration(path, DemoConfig())
    assert load_demonstration(path, DemoConfig(max_gap_s=0.5)).format == "c3d"


# --------------------------------------------------------------------------- heel strikes
def _events_file(tmp_path, strikes, **kw):
    ev = [("Foot Strike", "Right", s) for s in strikes]
    ev += [("Foot Strike", "Left", s + 0.55) for s in strikes]
    ev += [("Foot Off", "Right", s + 0.7) for s in strikes]
    return walker_c3d(tmp_path / "ev.c3d", events=ev, first_frame=51, **kw)[0]


@pytest.mark.slow
def test_foot_strike_events_give_phase_zero_when_there_is_no_force(tmp_path):
    right = [0.83, 1.93, 3.03, 4.13, 5.23, 6.33, 7.43, 8.53]  # first frame 51: the recording is 0.5-8.49 s
    path = _events_file(tmp_path, right)
    demo = load_demonstration(path, demo_cfg())
    np.testing.assert_allclose(demo.heel_strike_times, np.array(right[:-1]) - 0.5, atol=1e-5)
    res = learn(Config(), demo)
    assert res.summary["heel_strike_source"] == "events"
    np.testing.assert_allclose(res.strikes, np.array(right[:-1]) - 0.5, atol=1e-5)  # no kinematic delay
    left = load_demonstration(path, demo_cfg(side="Left"))
    np.testing.assert_allclose(left.heel_strike_times, np.array(right[:-1]) + 0.05, atol=1e-5)


def test_force_channel_comes_before_events(tmp_path):
    t, hip, knee = gait_signals(1.1, 6.0)
    names, xyz = lab_points(planar_walker(t, hip, knee))
    contact = (np.mod(t - 0.4, 1.1) < 0.66).astype(float) * 700.0
    path = write_c3d(tmp_path / "both.c3d", names, xyz, 100.0, analog_labels=["Fz"], analog=-contact[None],
                     events=[("Foot Strike", "Right", 0.9)])
    demo = load_demonstration(path, demo_cfg(vertical_force="Fz"))
    assert demo.heel_strike_times is not None
    res = learn(Config(), demo)
    assert res.summary["heel_strike_source"] == "force"
    # the -F channel was sign-normalised: strikes where the load rises, at 0.4 + k * 1.1 s
    assert np.max(np.abs(np.mod(res.strikes - 0.4 + 0.2, 1.1) - 0.2)) < 0.011


# --------------------------------------------------------------------------- axes
def test_negative_axes_map_onto_the_sagittal_plane(tmp_path):
    path, t, hip, knee = walker_c3d(tmp_path / "neg.c3d", forward="-x", up="-z")
    demo = load_demonstration(path, demo_cfg(forward_axis="-x", vertical_axis="-z"))
    assert np.max(np.abs(np.rad2deg(demo.hip) - hip)) < 0.01
    assert np.max(np.abs(np.rad2deg(demo.knee) - knee)) < 0.01
    assert np.corrcoef(demo.heel_forward, np.sin(np.deg2rad(hip)))[0, 1] > 0.5  # heel ahead when the hip flexes
    with pytest.raises(BipedError, match=r"knee flexion is mostly negative .*set demo\.c3d\.forward_axis=-x"):
        load_demonstration(path, demo_cfg(forward_axis="x", vertical_axis="-z"))
    with pytest.raises(BipedError, match="below the ankle marker .* up axis -z"):
        load_demonstration(path, demo_cfg(forward_axis="-x", vertical_axis="z"))


@pytest.mark.parametrize("forward,up", [("y", "z"), ("-y", "x"), ("z", "-y")])
def test_any_pair_of_axes(tmp_path, forward, up):
    path, t, hip, knee = walker_c3d(tmp_path / "ax.c3d", forward=forward, up=up, duration=5.0)
    demo = load_demonstration(path, demo_cfg(forward_axis=forward, vertical_axis=up))
    assert np.max(np.abs(np.rad2deg(demo.knee) - knee)) < 0.01


# --------------------------------------------------------------------------- broken files
def test_truncated_file_is_refused(tmp_path):
    path, *_ = walker_c3d(tmp_path / "w.c3d")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(BipedError, match="truncated"):
        load_demonstration(path, DemoConfig())


@pytest.mark.slow
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_corrupted_c3d_gives_biped_error_never_another_exception(tmp_path_factory, data):
    base = tmp_path_factory.mktemp("c3d") / "w.c3d"
    walker_c3d(base, duration=3.0, analog_labels=["Fz"], analog=np.ones((1, 300)), analog_rate=100.0,
               events=[("Foot Strike", "Right", 1.0)])
    raw = bytearray(base.read_bytes())
    for _ in range(data.draw(st.integers(1, 12))):
        i = data.draw(st.integers(0, len(raw) - 1))
        raw[i] = data.draw(st.integers(0, 255))
    raw = raw[: data.draw(st.integers(0, len(raw)))]
    path = base.with_name("bad.c3d")
    path.write_bytes(bytes(raw))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            load_demonstration(path, DemoConfig(c3d={"vertical_force": "Fz"}))
        except BipedError as exc:
            assert "\n" not in str(exc)
