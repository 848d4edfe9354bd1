"""The ankle from the demonstration (issue 19, item 3): markers (text, C3D, TRC), OpenSim, CSV, learn, weights."""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import BUNDLED_DEMO, gait_signals, write_csv
from test_c3d import bundled_as_c3d
from test_first_contact import write_trc
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.core.weights import WeightFile, load_weights
from bipedcli.infra.errors import BipedError
from bipedcli.inputs.demonstration import (
    load_demonstration,
    read_markers,
    sagittal_angles,
)
from bipedcli.inputs.learn import learn
from bipedcli.settings.config import Config, DemoConfig

runner = CliRunner()
#: a weight file written by bipedcli before the ankle (commit 55a1577, `biped learn` on the bundled demo)
OLD_WEIGHTS = Path(__file__).parent / "data" / "weights_hip_knee_55a1577.json"


def bundled_table() -> pd.DataFrame:
    header = BUNDLED_DEMO.read_text().splitlines()[0].lstrip("%").split()
    return pd.read_csv(BUNDLED_DEMO, sep=r"\s+", skiprows=1, header=None, names=header)


def ankle_by_hand(df: pd.DataFrame) -> np.ndarray:
    """Dorsiflexion (deg) with plain atan2(y, x) (X forward, Y up): the foot line heel -> 5th metatarsal
    against the shank knee -> lateral malleolus; 90 deg between them is 0, toes rotating up (counter-
    clockwise in this frame) positive."""
    shank = np.arctan2(df["RLM.PosY"] - df["RLEK.PosY"], df["RLM.PosX"] - df["RLEK.PosX"])
    foot = np.arctan2(df["RMT5.PosY"] - df["RHEE.PosY"], df["RMT5.PosX"] - df["RHEE.PosX"])
    a = np.rad2deg(foot - shank) - 90.0
    return (a + 180.0) % 360.0 - 180.0


def rms_deg(a, b) -> float:
    ok = np.isfinite(a) & np.isfinite(b)
    return float(np.sqrt(np.mean((a[ok] - b[ok]) ** 2)))


# --------------------------------------------------------------------------- markers
@pytest.mark.slow
def test_bundled_ankle_agrees_with_one_computed_by_hand():
    df = bundled_table()
    hand = ankle_by_hand(df).to_numpy()
    raw = read_markers(BUNDLED_DEMO, DemoConfig())
    assert raw.ankle is not None and np.isfinite(hand).sum() > 280
    assert rms_deg(np.rad2deg(raw.ankle), hand) < 1.0
    demo = load_demonstration(BUNDLED_DEMO, DemoConfig(lowpass_hz=None))  # gaps filled, no low-pass
    assert demo.ankle.size == hand.size and np.isfinite(demo.ankle).all()
    assert rms_deg(np.rad2deg(demo.ankle), hand) < 1.0
    # walking's ankle: about 30 deg of range, plantarflexed at push-off, a few degrees of dorsiflexion in stance
    assert 20 < np.ptp(hand[np.isfinite(hand)]) < 60 and np.nanmin(hand) < -15 and np.nanmax(hand) > 5
    filtered = load_demonstration(BUNDLED_DEMO, DemoConfig())
    assert rms_deg(np.rad2deg(filtered.ankle), hand) < 2.0  # the 6 Hz low-pass of hip and knee


def test_ankle_sign_on_made_up_geometry():
    """0 = foot perpendicular to the shank; toes up (or the shank tilted forward over a flat foot) positive."""
    def ankle(shank_deg, foot_up_deg):
        s, f = np.deg2rad(shank_deg), np.deg2rad(foot_up_deg)
        knee = (np.array([0.0]), np.array([0.5]))
        ank = (knee[0] - 0.4 * np.sin(s), knee[1] - 0.4 * np.cos(s))  # shank tilted forward by s: knee ahead
        heel = (ank[0] - 0.05, ank[1] - 0.05)
        toe = (heel[0] + 0.2 * np.cos(f), heel[1] + 0.2 * np.sin(f))
        pos = {"trunk": (knee[0], knee[1] + 1.0), "hip": (knee[0], knee[1] + 0.45), "knee": knee, "ankle": ank,
               "heel": heel, "toe": toe}
        return float(np.rad2deg(sagittal_angles(pos)[3][0]))

    assert ankle(0, 0) == pytest.approx(0, abs=1e-9)
    assert ankle(0, 15) == pytest.approx(15)  # toes up: dorsiflexion
    assert ankle(0, -20) == pytest.approx(-20)  # toes down: plantarflexion
    assert ankle(10, 0) == pytest.approx(10)  # shank forward over a flat foot: dorsiflexion
    pos = {"trunk": (0.0, 1.0), "hip": (0.0, 0.5), "knee": (0.0, 0.0), "ankle": (0.0, -0.4), "heel": (0.0, -0.45)}
    assert sagittal_angles(pos)[3] is None  # no toe marker, no ankle


def test_without_the_toe_marker_the_markers_read_as_today(tmp_path):
    df = bundled_table()
    text = BUNDLED_DEMO.read_text().splitlines()
    keep = [i for i, c in enumerate(df.columns) if not c.startswith("RMT5")]
    lines = ["% " + " ".join(df.columns[i] for i in keep)] + [
        " ".join(line.split()[i] for i in keep) for line in text[1:] if line.strip()]
    path = tmp_path / "no_toe.txt"
    path.write_text("\n".join(lines) + "\n")
    a, b = load_demonstration(BUNDLED_DEMO, DemoConfig()), load_demonstration(path, DemoConfig())
    assert b.ankle is None and a.ankle is not None
    assert np.array_equal(a.hip, b.hip) and np.array_equal(a.knee, b.knee)
    assert load_demonstration(BUNDLED_DEMO, DemoConfig(markers={"toe": None})).ankle is None


def test_c3d_and_trc_give_the_text_tables_ankle(tmp_path):
    txt = load_demonstration(BUNDLED_DEMO, DemoConfig(lowpass_hz=None))
    path, _ = bundled_as_c3d(tmp_path / "moore.c3d")
    c3d = load_demonstration(path, DemoConfig(lowpass_hz=None, c3d={"forward_axis": "-y", "vertical_force": "Fz2"}))
    assert c3d.ankle is not None and np.max(np.abs(c3d.ankle - txt.ankle)) < 1e-4
    df = bundled_table()
    t = df["TimeStamp"].to_numpy() - df["TimeStamp"].iloc[0]
    pts = {m: np.c_[df[f"{m}.PosX"], df[f"{m}.PosY"]] for m in ("RSHO", "RGTRO", "RLEK", "RLM", "RHEE", "RMT5")}
    trc = load_demonstration(write_trc(tmp_path / "walk.trc", t, pts), DemoConfig(lowpass_hz=None))
    assert trc.ankle is not None and np.max(np.abs(trc.ankle - txt.ankle)) < 1e-6


# --------------------------------------------------------------------------- OpenSim and CSV
def write_mot(path, t, cols: dict[str, np.ndarray]):
    lines = [path.name, "version=1", f"nRows={len(t)}", f"nColumns={len(cols) + 1}", "inDegrees=yes", "endheader",
             "\t".join(["time", *cols])]
    lines += ["\t".join([f"{tk:.4f}"] + [f"{cols[c][k]:.5f}" for c in cols]) for k, tk in enumerate(t)]
    path.write_text("\n".join(lines) + "\n")
    return path


def ankle_signal(t, period=1.2):
    """Dorsiflexion-positive ankle (deg): ~10 deg dorsiflexion in stance, ~-20 deg plantarflexion at push-off."""
    w = 2 * np.pi * t / period
    return -3 + 9 * np.sin(w) - 8 * np.cos(2 * w + 0.5)


def test_opensim_ankle_angle_r_is_dorsiflexion_positive(tmp_path):
    """OpenSim's ankle_angle_r (gait2392, Rajagopal 2016) is dorsiflexion positive: read with demo.mot.ankle_sign 1."""
    t, hip, knee = gait_signals(1.2, 8.0)
    ank = ankle_signal(t)
    assert DemoConfig().mot.ankle_column == "ankle_angle_r" and DemoConfig().mot.ankle_sign == 1
    with_ankle = write_mot(tmp_path / "a.mot", t, {"hip_flexion_r": hip, "knee_angle_r": -knee, "ankle_angle_r": ank})
    without = write_mot(tmp_path / "b.sto", t, {"hip_flexion_r": hip, "knee_angle_r": -knee})
    cfg = DemoConfig(lowpass_hz=None)
    a, b = load_demonstration(with_ankle, cfg), load_demonstration(without, cfg)
    assert np.max(np.abs(np.rad2deg(a.ankle) - ank)) < 1e-3  # same sign as the file: dorsiflexion positive
    assert b.ankle is None and np.array_equal(a.hip, b.hip) and np.array_equal(a.knee, b.knee)
    flipped = load_demonstration(with_ankle, DemoConfig(lowpass_hz=None, mot={**cfg.mot.model_dump(), "ankle_sign": -1}))
    assert np.allclose(flipped.ankle, -a.ankle)


@pytest.mark.parametrize("column", ["ankle_dorsiflexion_deg", "ankle_flexion_deg", None])
def test_csv_with_and_without_an_ankle_column(tmp_path, column):
    t, hip, knee = gait_signals(1.1, 8.0)
    base = write_csv(tmp_path / "base.csv", t, hip, knee)
    if column is None:
        path = base
    else:
        path = tmp_path / "ankle.csv"
        rows = [f"time_s,hip_flexion_deg,knee_flexion_deg,{column}"]
        rows += [f"{a:.5f},{b:.5f},{c:.5f},{d:.5f}" for a, b, c, d in zip(t, hip, knee, ankle_signal(t, 1.1))]
        path.write_text("\n".join(rows) + "\n")
    cfg = DemoConfig(lowpass_hz=None)
    demo, ref = load_demonstration(path, cfg), load_demonstration(base, cfg)
    assert np.array_equal(demo.hip, ref.hip) and np.array_equal(demo.knee, ref.knee)
    if column is None:
        assert demo.ankle is None
    else:
        assert np.max(np.abs(np.rad2deg(demo.ankle) - ankle_signal(t, 1.1))) < 1e-3
    assert load_demonstration(path, DemoConfig(csv={**cfg.csv.model_dump(), "ankle_column": None})).ankle is None


def _csv_with_an_ankle_gap(tmp_path):
    """A gait CSV whose ankle column lacks 100 samples (1 s) in a row."""
    t, hip, knee = gait_signals(1.1, 8.0)
    ank = ankle_signal(t, 1.1)
    ank[100:200] = np.nan
    path = tmp_path / "gap.csv"
    rows = ["time_s,hip_flexion_deg,knee_flexion_deg,ankle_dorsiflexion_deg"]
    rows += [f"{a:.5f},{b:.5f},{c:.5f},{d:.5f}" for a, b, c, d in zip(t, hip, knee, ank)]
    path.write_text("\n".join(rows).replace("nan", "") + "\n")
    return path


def test_an_ankle_with_a_long_gap_is_dropped_with_a_note(tmp_path):
    path = _csv_with_an_ankle_gap(tmp_path)
    demo = load_demonstration(path, DemoConfig())
    assert demo.ankle is None and any("ankle_dorsiflexion_deg not used" in n for n in demo.notes)


# --------------------------------------------------------------------------- learn and weights
def test_learn_adds_an_ankle_and_leaves_hip_and_knee_as_they_were():
    cfg = Config()
    demo = load_demonstration(BUNDLED_DEMO, cfg.demo)
    res = learn(cfg, demo)
    assert list(res.weights.joints) == ["hip", "knee", "ankle"] and res.summary["joints"] == ["hip", "knee", "ankle"]
    ank = res.weights.joints["ankle"]
    assert ank.fit_nrmse < 0.01 and -0.3 < ank.y_m < 0.1 and res.summary["warnings"] == []
    old = learn(cfg, replace(demo, ankle=None))
    assert list(old.weights.joints) == ["hip", "knee"] and "ankle" not in old.summary["fit_nrmse"]
    for j in ("hip", "knee"):
        assert res.weights.joints[j] == old.weights.joints[j]  # the ankle changes nothing of hip and knee
    assert res.weights.period_s == old.weights.period_s
    # and they are those of the weight file written before the ankle existed (same defaults)
    before = load_weights(OLD_WEIGHTS)
    for j in ("hip", "knee"):
        np.testing.assert_allclose(np.array(res.weights.joints[j].weights), np.array(before.joints[j].weights),
                                   rtol=0, atol=1e-12)
        assert res.weights.joints[j].y_m == pytest.approx(before.joints[j].y_m, abs=1e-12)


def test_a_weight_file_of_before_the_ankle_loads(tmp_path):
    w = load_weights(OLD_WEIGHTS)
    assert set(w.joints) == {"hip", "knee"} and w.primitive("hip") is not None
    res = runner.invoke(app, ["inspect", str(OLD_WEIGHTS)])
    assert res.exit_code == 0 and "\nankle " not in res.output and "\nknee " in res.output


def test_a_weight_file_with_an_ankle_loads_and_one_without_a_knee_is_refused(tmp_path):
    raw = json.loads(OLD_WEIGHTS.read_text())
    raw["joints"]["ankle"] = raw["joints"]["knee"]
    WeightFile.model_validate(raw)
    del raw["joints"]["knee"]
    path = tmp_path / "w.json"
    path.write_text(json.dumps(raw))
    with pytest.raises(BipedError, match="'hip' and 'knee'"):
        load_weights(path)


@pytest.mark.slow
def test_learn_cli_mentions_the_ankles_fit(tmp_path):
    res = runner.invoke(app, ["learn", "--out", str(tmp_path / "l")])
    assert res.exit_code == 0, res.output
    assert "NRMSE hip" in res.output and ", ankle 0.0" in res.output
    w = load_weights(tmp_path / "l" / "weights.json")
    assert set(w.joints) == {"hip", "knee", "ankle"}


@pytest.mark.slow
def test_learn_says_when_the_ankle_is_dropped(tmp_path):
    path = _csv_with_an_ankle_gap(tmp_path)
    res = runner.invoke(app, ["learn", "--demo", str(path), "--out", str(tmp_path / "l")])
    assert res.exit_code == 0, res.output
    assert "note     ankle_dorsiflexion_deg not used" in res.output and ", ankle" not in res.output
    s = json.loads((tmp_path / "l" / "summary.json").read_text())
    assert s["joints"] == ["hip", "knee"] and s["demo"]["notes"]
