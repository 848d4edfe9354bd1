"""A walk of the robot as the demonstration (the paper's Section 6): bipedcli.inputs.robot_walk, `biped learn --demo`
on a walk folder, the bundled demos/robot_walk/ (regenerated and compared), bad input (one line, exit 2)."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from bipedcli import api
from bipedcli.cli.app import app
from bipedcli.core.dmp import TWO_PI, FourierCycle
from bipedcli.infra.paths import DEMOS
from bipedcli.inputs.robot_walk import main as export_main

runner = CliRunner()
BUNDLED = DEMOS / "robot_walk"


def _walk_folder(folder, period=0.8, strike_phase=1.1, duration=20.0, rate=200.0, leg="R", suffix=".parquet"):
    """A fabricated walk folder: leg's hip and knee periodic with ``period``; its heel strikes where the hip's phase
    is ``strike_phase`` (not at a peak or a zero: phase 0 must be put there, not found in the angles)."""
    t = np.round(np.arange(0.0, duration, 1.0 / rate), 6)
    w = TWO_PI * t / period
    hip = 0.2 * np.cos(w) + 0.05 * np.sin(2 * w) - 0.1
    knee = 0.4 - 0.3 * np.cos(w + 0.9) + 0.1 * np.cos(2 * w)
    other = "L" if leg == "R" else "R"
    ts = pd.DataFrame({"time_s": t, f"q_{leg}_HIP": hip, f"q_{leg}_KNEE": knee,
                       f"q_{other}_HIP": -hip, f"q_{other}_KNEE": knee})
    k = np.arange(0, int(duration / period))
    strikes = (strike_phase / TWO_PI + k) * period
    steps = pd.DataFrame({"time_s": np.concatenate([strikes, strikes + period / 2]),
                          "leg": [leg] * k.size + [other] * k.size}).sort_values("time_s")
    folder.mkdir(parents=True, exist_ok=True)
    if suffix == ".parquet":
        ts.to_parquet(folder / "timeseries.parquet")
        steps.to_parquet(folder / "steps.parquet")
    else:
        ts.to_csv(folder / "timeseries.csv", index=False)
        steps.to_csv(folder / "steps.csv", index=False)
    return strikes


@pytest.mark.parametrize("suffix", [".parquet", ".csv"])
def test_phase_0_is_the_walks_measured_heel_strike_and_the_period_its_stride(tmp_path, suffix):
    period, strike_phase = 0.8, 1.1
    strikes = _walk_folder(tmp_path / "w", period, strike_phase, suffix=suffix)
    cfg = api.config(**{"demo.walk.from_s": 5.0})
    learned = api.learn(cfg, tmp_path / "w")
    s = learned.summary
    assert s["demo"]["format"] == "walk" and s["heel_strike_source"] == "events"
    assert s["period_s"] == pytest.approx(period, rel=2e-3)  # FFT + autocorrelation, as for a human recording
    kept = strikes[strikes >= 5.0] - 5.0
    assert np.allclose(s["heel_strikes_s"], kept)  # the measured strikes, none moved
    # the learned cycle at phase 0 is the leg's angle at its strikes (the hip's own phase there: strike_phase)
    cycle = FourierCycle.fit(learned.phase, learned.demo.hip, 10)
    expected = 0.2 * np.cos(strike_phase) + 0.05 * np.sin(2 * strike_phase) - 0.1
    assert float(cycle(np.array([0.0]))[0]) == pytest.approx(expected, abs=2e-3)
    assert learned.weights.joints["hip"].demo_cycle[0] == pytest.approx(expected, abs=2e-3)


def test_commanded_angles_are_read_from_the_des_columns(tmp_path):
    _walk_folder(tmp_path / "w")
    ts = pd.read_parquet(tmp_path / "w" / "timeseries.parquet")
    ts["des_R_HIP"], ts["des_R_KNEE"] = ts["q_R_HIP"] + 0.05, ts["q_R_KNEE"] * 1.1
    ts.to_parquet(tmp_path / "w" / "timeseries.parquet")
    measured = api.learn(api.config(**{"demo.walk.from_s": 5.0}), tmp_path / "w").demo
    commanded = api.learn(api.config(**{"demo.walk.from_s": 5.0, "demo.walk.angles": "commanded"}), tmp_path / "w").demo
    assert np.allclose(commanded.hip, measured.hip + 0.05, atol=1e-3)
    assert np.allclose(commanded.knee, 1.1 * measured.knee, atol=1e-3)


def test_the_left_leg_reads_its_own_joints_and_strikes(tmp_path):
    strikes = _walk_folder(tmp_path / "w", leg="L")
    cfg = api.config(**{"demo.walk.leg": "L", "demo.walk.from_s": 5.0})
    s = api.learn(cfg, tmp_path / "w" / "timeseries.parquet").summary
    assert np.allclose(s["heel_strikes_s"], strikes[strikes >= 5.0] - 5.0)


def test_the_bundled_robot_walk_learns_with_phase_0_at_its_measured_strikes():
    steps = pd.read_csv(BUNDLED / "steps.csv", comment="#")
    ts = pd.read_csv(BUNDLED / "timeseries.csv", comment="#")
    learned = api.learn(api.config(), "robot_walk")  # a bundled demonstration by its name, from any folder
    s = learned.summary
    right = steps.loc[steps["leg"] == "R", "time_s"].to_numpy()
    assert np.allclose(s["heel_strikes_s"], right - ts["time_s"].iloc[0], atol=1e-9)
    assert s["period_s"] == pytest.approx(np.diff(right).mean(), rel=0.01)  # a stride: two of the walk's steps
    assert s["period_s"] == pytest.approx(2 * np.diff(steps["time_s"]).mean(), rel=0.01)
    assert set(learned.weights.joints) == {"hip", "knee"} and max(s["fit_nrmse"].values()) < 0.01


@pytest.mark.parametrize("name", ["robot_walk", "robot_walk_spring_boom"])
def test_regenerating_a_bundled_robot_walk_gives_the_same_files(tmp_path, monkeypatch, name):
    """The two commands in the header, run again: the same files, byte for byte."""
    head = (DEMOS / name / "timeseries.csv").read_text().splitlines()[:4]
    walk_cmd, export_cmd = head[2].removeprefix("#   ").split(), head[3].removeprefix("#   ").split()
    assert walk_cmd[:2] == ["biped", "walk"] and walk_cmd[-2:] == ["--out", "W"]
    assert export_cmd[:4] == ["python", "-m", "bipedcli.inputs.robot_walk", "W"]
    res = runner.invoke(app, ["walk", *walk_cmd[2:-1], str(tmp_path / "W"), "-q"])  # ... --out W
    assert res.exit_code == 0, res.output
    monkeypatch.chdir(tmp_path)
    assert export_main([str(tmp_path / "W"), *export_cmd[4:]]) == 0  # OUT LEG FROM_S [BASE] as in the header
    for table in ("timeseries.csv", "steps.csv"):
        assert (tmp_path / "demos" / name / table).read_text() == (DEMOS / name / table).read_text(), table


def _bad(tmp_path, demo, *sets):
    res = runner.invoke(app, ["learn", "--demo", str(demo), *[a for s in sets for a in ("--set", s)],
                              "--out", str(tmp_path / "out")])
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and "Traceback" not in res.output, res.output
    assert not (tmp_path / "out").exists()
    return lines[0]


def test_bad_walks_are_one_line_and_exit_2(tmp_path):
    _walk_folder(tmp_path / "w")
    assert "(a folder), nor a walk's output folder" in _bad(tmp_path, tmp_path)  # a folder that is no walk
    assert "no column 'q_X_HIP'" in _bad(tmp_path, tmp_path / "w", "demo.walk.leg=X")
    assert "before demo.walk.from_s" in _bad(tmp_path, tmp_path / "w", "demo.walk.from_s=100")
    (tmp_path / "nosteps").mkdir()
    (tmp_path / "w" / "timeseries.parquet").rename(tmp_path / "nosteps" / "timeseries.parquet")
    assert "no steps.parquet beside it" in _bad(tmp_path, tmp_path / "nosteps")
    _walk_folder(tmp_path / "c", suffix=".csv")
    text = (tmp_path / "c" / "timeseries.csv").read_text().splitlines()
    text[50] = text[50].split(",")[0] + ",oops," + ",".join(text[50].split(",")[2:])
    (tmp_path / "c" / "timeseries.csv").write_text("\n".join(text) + "\n")
    assert "non-numeric" in _bad(tmp_path, tmp_path / "c", "demo.walk.from_s=0")
    _walk_folder(tmp_path / "s", suffix=".csv")
    (tmp_path / "s" / "steps.csv").write_text("time_s,leg\n1.0,L\n")
    assert "no heel strike of leg R" in _bad(tmp_path, tmp_path / "s", "demo.walk.from_s=0")
    (tmp_path / "p").mkdir()
    (tmp_path / "p" / "timeseries.parquet").write_bytes(b"not parquet")
    (tmp_path / "p" / "steps.parquet").write_bytes(b"not parquet")
    assert "cannot read the walk's time series" in _bad(tmp_path, tmp_path / "p")


def test_the_export_refuses_bad_input_in_one_line(tmp_path, capsys):
    assert export_main([str(tmp_path / "nowhere"), str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and not (tmp_path / "out").exists()


def test_a_bundled_demo_by_name_never_replaces_the_users_path(tmp_path, monkeypatch):
    from bipedcli.infra.errors import BipedError
    from bipedcli.infra.paths import demo_source

    monkeypatch.chdir(tmp_path)
    assert demo_source("robot_walk") == BUNDLED and demo_source(None).name == "moore2015_subject7_rawdata.txt"
    with pytest.raises(BipedError, match="not found"):
        api.learn(api.config(), tmp_path / "robot_walk")  # absolute: the user's, missing
    _walk_folder(tmp_path / "robot_walk")  # a folder of the user's of that name wins over the bundled one
    assert demo_source("robot_walk") == Path("robot_walk")


@pytest.mark.slow
def test_the_papers_procedure_walks_on_the_spring_boom_variant_from_ten_seeds():
    """configs/experiment_spring_boom_walk.yaml (the spring-boom robot's own walk as the demonstration, the paper's
    hardware numbers): seeds 1..10 walk 60 s (measured: step period 0.330-0.343 s, the paper about 0.37 s), omega
    lagging far below pi/T (K0 ln n)."""
    from bipedcli.experiments.walk import run_walk
    from bipedcli.runs.stages import weights_and_inputs
    from bipedcli.settings.config import load_config

    name = "experiment_spring_boom_walk.yaml"
    weights, _ = weights_and_inputs(None, load_config(name))
    assert weights.heel_strike_source == "events"
    for seed in range(1, 11):
        s = run_walk(load_config(name, [f"seed={seed}", "sim.duration_s=60", "sim.log_every=50"]), weights).summary
        assert not s["fell"] and s["n_steps"] > 140, (seed, s["fall_time_s"], s["n_steps"])
        assert 0.30 <= s["step_period_s"] <= 0.40 and s["pi_over_omega_s"] > 1.2 * s["step_period_s"], seed
