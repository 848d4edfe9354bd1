"""The paper's hardware settings (Section 6) in simulation: configs/experiment_spring_boom.yaml (the human recording on
the spring-boom variant) through reproduce and the report; configs/experiment.yaml (the paper's procedure: a walk of
the default robot as the demonstration) holds the paper's numbers."""

import json

import pytest
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.settings.paper import EXPERIMENT_STEP_PERIOD_S

runner = CliRunner()


@pytest.mark.slow
def test_reproduce_with_the_hardware_settings(tmp_path):
    out = tmp_path / "exp"
    # the stability analyses are left out: nothing below reads them (the walk, the report's Section 6 and its rows)
    res = runner.invoke(app, ["reproduce", "--quick", "--config", "experiment_spring_boom.yaml",
                              "--set", "sim.duration_s=30", "--set", "sweep.phase_step_rad=1.5",
                              "--skip", "floquet", "--skip", "prc", "--skip", "gsn", "--out", str(out), "-q"])
    assert res.exit_code == 0, res.output
    assert [p.name for p in out.glob("walk_*")] == ["walk_anneal"]  # one walk: K = K0/n has no K to vary
    s = json.loads((out / "walk_anneal" / "summary.json").read_text())
    assert not s["fell"] and 0.35 <= s["step_period_s"] <= 0.40
    report = json.loads((out / "report" / "report.json").read_text())
    row = next(r for r in report["paper_vs_ours"] if r["quantity"].startswith("stepping period, hardware settings"))
    assert row["paper"] == EXPERIMENT_STEP_PERIOD_S.value and row["ours"] == pytest.approx(s["step_period_s"])
    assert not any(r["quantity"].startswith("stepping period, K =") for r in report["paper_vs_ours"])
    page = (out / "report" / "report.html").read_text()
    assert "Section 6: the hardware settings in simulation" in page and "K0 ln n" in page


@pytest.mark.parametrize("name", ["experiment.yaml", "experiment_spring_boom.yaml",
                                  "experiment_spring_boom_walk.yaml"])
def test_experiment_yaml_holds_the_papers_hardware_settings(name):
    from bipedcli.settings import paper
    from bipedcli.settings.config import Config, load_config

    cfg = load_config(name)
    c = cfg.cpg
    assert (c.omega0_rad_s, c.anneal, c.anneal_k0, c.reset_offset_rad) == (
        paper.EXPERIMENT_OMEGA0_RAD_S, True, paper.EXPERIMENT_K0, paper.EXPERIMENT_RESET_OFFSET_RAD)
    if name == "experiment.yaml":  # the paper's procedure: the default robot, learning from its own walk
        assert (cfg.robot, cfg.pd, cfg.first_step, cfg.heel_strike) == (
            Config().robot, Config().pd, Config().first_step, Config().heel_strike)
        assert cfg.demo.path == "robot_walk"


@pytest.mark.slow
def test_hardware_settings_walk_60_s_from_ten_seeds_at_about_the_papers_period():
    """Issue 13's acceptance on its variant: experiment_spring_boom.yaml, seeds 1..10, 60 s each: none falls, every
    stepping period (the mean of the last 20 steps) within 0.35-0.40 s (the paper: about 0.37 s), with omega still far
    below pi/T."""
    from bipedcli.experiments.walk import run_walk
    from bipedcli.runs.stages import weights_and_inputs
    from bipedcli.settings.config import load_config

    weights, _ = weights_and_inputs(None, load_config("experiment_spring_boom.yaml"))
    for seed in range(1, 11):
        cfg = load_config("experiment_spring_boom.yaml", [f"seed={seed}", "sim.duration_s=60", "sim.log_every=50"])
        s = run_walk(cfg, weights).summary
        assert not s["fell"] and s["n_steps"] > 140, (seed, s["fall_time_s"], s["n_steps"])
        assert 0.35 <= s["step_period_s"] <= 0.40, (seed, s["step_period_s"])
        assert s["pi_over_omega_s"] > 1.2 * s["step_period_s"]  # K0 ln n: omega lags (the report says why)
