"""What a new user meets first (issue 20): other input formats (.trc, .sto), warnings where a result is
probably wrong (a knee sign, a walk still converging, a partial D), `biped report` after `biped reproduce`,
one value for every number, --fail-on-fall."""

import json
import re

import numpy as np
import pandas as pd
import pytest
from conftest import BUNDLED_DEMO, gait_signals
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.experiments.score import describe, score
from bipedcli.experiments.walk import walk_warnings
from bipedcli.inputs.demonstration import load_demonstration
from bipedcli.inputs.learn import plausibility
from bipedcli.settings.config import load_config

runner = CliRunner()
MARKERS = ("RSHO", "RGTRO", "RLEK", "RLM", "RHEE")


def write_trc(path, t, points: dict, units="mm", scale=1000.0):
    """A TRC file as OpenSim writes it: X forward, Y up, Z lateral; positions in ``units``."""
    names = list(points)
    lines = ["PathFileType\t4\t(X/Y/Z)\t" + path.name,
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
             f"100.00\t100.00\t{len(t)}\t{len(names)}\t{units}\t100.00\t1\t{len(t)}",
             "Frame#\tTime\t" + "".join(f"{n}\t\t\t" for n in names),
             "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(len(names))), ""]
    for k, tk in enumerate(t):
        cells = [str(k + 1), f"{tk:.3f}"]
        for n in names:
            x, y = points[n][k]
            cells += ["" if not np.isfinite(x) else f"{scale * x:.4f}", "" if not np.isfinite(y) else f"{scale * y:.4f}",
                      f"{scale * 0.1:.4f}"]
        lines.append("\t".join(cells))
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.slow
def test_a_trc_file_gives_the_same_angles_as_the_marker_table(tmp_path):
    raw = pd.read_csv(BUNDLED_DEMO, sep=r"\s+", comment=None, skiprows=1, header=None)
    header = BUNDLED_DEMO.read_text().splitlines()[0].lstrip("%").split()
    raw.columns = header
    t = raw["TimeStamp"].to_numpy() - raw["TimeStamp"].iloc[0]
    pts = {m: np.c_[raw[f"{m}.PosX"], raw[f"{m}.PosY"]] for m in MARKERS}
    trc = write_trc(tmp_path / "walk.trc", t, pts)
    cfg = load_config()
    a = load_demonstration(BUNDLED_DEMO, cfg.demo)
    b = load_demonstration(trc, cfg.demo)
    assert b.format == "trc" and a.hip.size == b.hip.size
    assert np.max(np.abs(a.hip - b.hip)) < 1e-6 and np.max(np.abs(a.knee - b.knee)) < 1e-6
    res = runner.invoke(app, ["learn", "--demo", str(trc), "--out", str(tmp_path / "l"), "--json", "-q"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert abs(s["period_s"] - 1.19) < 0.05 and s["heel_strike_source"].startswith("heel")
    bad = write_trc(tmp_path / "bad.trc", t, {k: v for k, v in pts.items() if k != "RLEK"})
    res = runner.invoke(app, ["learn", "--demo", str(bad), "--out", str(tmp_path / "l2")])
    assert res.exit_code == 2 and "no marker 'RLEK' (demo.markers.knee)" in res.output


def write_mot(path, t, hip_deg, knee_deg):
    lines = [path.name, "version=1", f"nRows={len(t)}", "nColumns=3", "inDegrees=yes", "endheader",
             "time\thip_flexion_r\tknee_angle_r"]
    lines += [f"{a:.4f}\t{b:.5f}\t{c:.5f}" for a, b, c in zip(t, hip_deg, knee_deg)]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.slow
def test_sto_files_read_like_mot_and_a_knee_sign_mistake_is_warned_with_its_fix(tmp_path):
    t, hip, knee = gait_signals(1.2, 8.0)
    good = write_mot(tmp_path / "walk.sto", t, hip, -knee)  # OpenSim: knee_angle_r is flexion-negative
    res = runner.invoke(app, ["learn", "--demo", str(good), "--out", str(tmp_path / "a"), "--json"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert s["demo"]["format"] == "mot" and s["warnings"] == [] and 0 < s["y_m_rad"]["knee"]
    wrong = write_mot(tmp_path / "wrong.mot", t, hip, knee)  # flexion-positive: flipped by the default sign
    res = runner.invoke(app, ["learn", "--demo", str(wrong), "--out", str(tmp_path / "b"), "--json"])
    assert res.exit_code == 0
    s = json.loads(res.stdout)
    assert s["y_m_rad"]["knee"] < 0 and len(s["warnings"]) == 1
    assert "warning" in res.stderr and "demo.mot.knee_sign (now -1): try --set demo.mot.knee_sign=1" in res.stderr
    assert plausibility({"hip": 0.1, "knee": 0.4}, "csv") == []
    assert "--set demo.csv.hip_sign=-1" in plausibility({"hip": -1.2, "knee": 0.4}, "csv", {"hip": 1})[0]


def test_a_walk_still_converging_is_warned_with_how_long_to_run():
    s = {"fell": False, "n_steps": 50, "sim_time_s": 20.0, "omega_change_last_steps": 0.13}
    (w,) = walk_warnings(s)
    assert "+13.0%" in w and "--duration 60" in w
    assert walk_warnings(dict(s, omega_change_last_steps=0.001)) == []
    assert walk_warnings(dict(s, fell=True)) == []
    assert "too few" in walk_warnings(dict(s, n_steps=12, omega_change_last_steps=None))[0]


@pytest.mark.slow
def test_a_short_walk_says_so_and_fail_on_fall_exits_1(tmp_path):
    res = runner.invoke(app, ["walk", "--duration", "6", "--out", str(tmp_path / "w"), "-q"])
    assert res.exit_code == 0 and "warning" in res.stderr and "too few" in res.stderr
    res = runner.invoke(app, ["walk", "--duration", "6", "--set", "cpg.hip_offset_rad=0.6", "--fail-on-fall",
                              "--out", str(tmp_path / "f"), "--json"])
    assert json.loads(res.stdout)["fell"] and res.exit_code == 1


def test_a_partial_d_is_warned_with_what_it_lacks():
    s = score({"step_period_s": 0.39, "omega_rad_s": 8.0})
    lines = describe(s)
    assert "over 2 of 7 numbers" in lines[0]
    warn = next(line for line in lines if line.startswith("warning"))
    assert "push sweep" in warn and "period" not in warn.split("missing:")[1].split(")")[0]
    assert not any(line.startswith("warning") for line in describe(score(dict.fromkeys(s["terms"], 1.0))))


@pytest.mark.slow
def test_report_after_reproduce_needs_no_arguments_and_shows_the_clis_d(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    # a small push grid (3 phases, searched to 1 N): the score and the report read the same table either way
    tiny_sweep = ["sweep.phase_step_rad=3.0", "sweep.warmup_s=8", "sweep.judge_s=1.5", "sweep.progress_window_s=1.0",
                  "sweep.min_progress_m=0.2", "sweep.force_max_n=9", "sweep.coarse_step_n=3", "sweep.resolution_n=1"]
    res = runner.invoke(app, ["reproduce", "--quick", "--skip", "prc", "--skip", "gsn", "--skip", "floquet",
                              "--set", "sim.duration_s=20", *[a for s in tiny_sweep for a in ("--set", s)],
                              "--json", "-q"])
    assert res.exit_code == 0, res.output
    d_cli = json.loads(res.stdout)["score"]["D"]
    res = runner.invoke(app, ["report", "-q"])
    assert res.exit_code == 0, res.output
    page = (tmp_path / "results" / "reproduce" / "report" / "report.html").read_text()
    assert re.search(r"id='score-d'>([^<]*)<", page).group(1) == f"{d_cli:.3f}"
    # one value per number: the no-reset push at 1.1 rad is the score's (interpolated), in the table and the score
    assert page.count("push, forward, without reset, at phi = 1.1") == 1


def test_biped_config_lists_every_key_and_a_typo_gets_the_nearest(tmp_path):
    res = runner.invoke(app, ["config", "--json"])
    assert res.exit_code == 0
    keys = {k["key"]: k for k in json.loads(res.stdout)["keys"]}
    assert keys["cpg.amplitude_r0"]["source"] == "paper" and keys["cpg.amplitude_r0"]["value"] == 0.7
    assert keys["pd.kp_hip"]["source"] == "ours" and "low-gain" in keys["pd.kp_hip"]["why"]
    assert keys["sim.duration_s"]["unit"] == "s" and keys["cpg.omega0_rad_s"]["unit"] == "rad/s"
    res = runner.invoke(app, ["config", "cpg", "--set", "cpg.coupling_gain=2.5"])
    assert res.exit_code == 0 and "cpg.coupling_gain" in res.output and "2.5" in res.output
    assert "pd.kp_hip" not in res.output
    res = runner.invoke(app, ["walk", "--set", "cpg.coupling_gian=1", "--out", str(tmp_path / "w")])
    assert res.exit_code == 2 and "did you mean 'cpg.coupling_gain'" in res.output


def test_biped_view_finds_the_recording_and_says_what_to_do_without_a_display(tmp_path, monkeypatch):
    run = tmp_path / "walk"
    run.mkdir()
    (run / "walk.rrd").write_bytes(b"RRF2")
    res = runner.invoke(app, ["view", str(tmp_path), "--dry-run"])
    assert res.exit_code == 0 and res.output.strip().endswith(str(run / "walk.rrd"))
    assert "--web-viewer" in runner.invoke(app, ["view", str(run / "walk.rrd"), "--web", "--dry-run"]).output
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    res = runner.invoke(app, ["view", str(run)])
    assert res.exit_code == 2 and "biped view --web" in res.output
    res = runner.invoke(app, ["view", str(tmp_path / "none")])
    assert res.exit_code == 2 and "not a .rrd" in res.output


def test_every_subpackage_is_in_the_wheel():
    """pyproject.toml lists the packages by name (the asset folders are mapped in): a new subpackage must be
    listed or a non-editable install lacks it."""
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    listed = set(tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(root).parts) for p in (root / "bipedcli").rglob("__init__.py")}
    assert found <= listed, sorted(found - listed)
