"""`biped calibrate` (issue 11): a tiny fit, its outputs, the cache that makes a rerun free."""

import json

import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.infra.errors import BipedError
from bipedcli.runs.calibrate import load_calibration, needed_series
from bipedcli.settings.config import load_config

pytestmark = pytest.mark.slow  # end-to-end studies/reproduce runs: the full suite, not the fast tier

runner = CliRunner()

TINY = """
name: tiny
base:
  sim.duration_s: 8
  sweep.warmup_s: 8
  sweep.judge_s: 1.5
  sweep.progress_window_s: 1.0
  sweep.force_max_n: 12
  sweep.coarse_step_n: 3
  sweep.resolution_n: 0.5
  sweep.phase_step_rad: 2.0
parameters:
  robot.boom.mass_x_kg: [1.2, 1.5]
  cpg.reset_offset_rad: [0.1, 0.5]
targets: [step_period_s, omega_rad_s, fwd_reset_max_n]
fit_overrides: {sweep.phase_step_rad: 3.0}
optimizer: {popsize: 2, maxiter: 1, seed: 3}
robust: {seeds: 2, duration_s: 4}
check: {seeds: 2, duration_s: 10, robustness_set: ROBUSTNESS_SET}
"""
ROB = "quick: {seeds: 1, duration_s: 3}\nconditions:\n  - name: as configured\n  - name: com z +1 cm\n" \
      "    overrides: {robot.torso.com_z_m: {add: 0.01}}\n"


def test_calibration_files_are_strict(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text(TINY.replace("targets: [step_period_s", "targets: [nonsense, step_period_s"))
    with pytest.raises(BipedError, match="targets"):
        load_calibration(p)
    p.write_text(TINY.replace("robot.boom.mass_x_kg: [1.2, 1.5]", "dmp.n_kernels: [10, 40]"))
    with pytest.raises(BipedError, match="learning keys"):
        load_calibration(p)
    assert needed_series(["step_period_s", "fwd_reset_min_n"]) == (["forward"], ["phase_reset"])
    assert needed_series(["omega_rad_s"]) == ([], [])


def test_bundled_calibration_loads():
    from pathlib import Path

    c = load_calibration(Path(__file__).resolve().parent.parent / "configs" / "calibrate.yaml")
    assert set(c.targets) == {"step_period_s", "omega_rad_s", "fwd_reset_max_n", "fwd_reset_min_n"}
    assert "cpg.reset_offset_rad" not in c.parameters and c.check.robustness  # issue 26 item 5
    defaults = load_config(None)
    for key in c.parameters:  # only keys the defaults use: a default inside the bounds, not switched off
        node = defaults
        for part in key.split("."):
            node = getattr(node, part)
        assert node and c.parameters[key][0] <= node <= c.parameters[key][1], key


def test_a_tiny_calibration_writes_its_outputs_and_a_rerun_reuses_every_evaluation(tmp_path):
    calib = tmp_path / "c.yaml"
    (tmp_path / "rob.yaml").write_text(ROB)
    calib.write_text(TINY.replace("ROBUSTNESS_SET", str(tmp_path / "rob.yaml")))
    out = tmp_path / "out"
    res = runner.invoke(app, ["calibrate", str(calib), "--workers", "2", "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert s["evaluations_computed_now"] > 0 and s["evaluations"] >= 5
    ev = pd.read_parquet(out / "calibration.parquet")
    assert len(ev) == s["evaluations"] and {"objective", "robot.boom.mass_x_kg", "D_fit"} <= set(ev.columns)
    cfg = load_config(out / "calibrated.yaml")  # a full config file
    assert cfg.robot.boom.mass_x_kg == pytest.approx(s["best"]["robot.boom.mass_x_kg"])
    assert yaml.safe_load((out / "calibrated.yaml").read_text())["sweep"]["phase_step_rad"] == 2.0
    sc = s["check"]["scores"]
    assert sc["defaults"]["held_out"]["D"] is not None and sc["calibrated"]["fitted"]["D"] is not None
    assert (out / "convergence.png").stat().st_size > 0
    assert s["check"]["seed_walks"]["of"] == 2
    rob = json.loads((out / "robustness" / "summary.json").read_text())  # the calibrated config on the set
    assert s["check"]["robustness"]["fraction_passed"] == rob["fraction_passed"] and rob["walks"] == 2
    assert yaml.safe_load((out / "robustness" / "config.yaml").read_text())["robot"]["boom"]["mass_x_kg"] == \
        pytest.approx(s["best"]["robot.boom.mass_x_kg"])
    res = runner.invoke(app, ["calibrate", str(calib), "--workers", "2", "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    s2 = json.loads(res.stdout)
    assert s2["evaluations_computed_now"] == 0 and s2["best"] == s["best"]
    pd.testing.assert_frame_equal(ev, pd.read_parquet(out / "calibration.parquet"))
    # the four files are one set (issue 21, 16): a run that fails while writing them leaves the previous four
    before = {n: (out / n).read_bytes() for n in ("calibrated.yaml", "calibration.parquet", "convergence.png")}
    from bipedcli.runs import calibrate as cal

    def broken(*_):
        raise MemoryError("while drawing")
    mp = pytest.MonkeyPatch()
    mp.setattr(cal, "convergence_figure", broken)
    try:
        res = runner.invoke(app, ["calibrate", str(calib), "--workers", "2", "--out", str(out), "--json"])
    finally:
        mp.undo()
    assert res.exit_code == 2
    assert {n: (out / n).read_bytes() for n in before} == before


def test_an_evaluation_sweeps_as_the_sweep_does_neighbour_bracket_included(monkeypatch):
    """The fitting sweep inside an evaluation is the sweep's job: with sweep.bracket: neighbour, the phases after a
    chain's first start from their neighbour's result (as `biped perturb sweep` does), and the trials add up."""
    import bipedcli.experiments.sweep as sweep
    from bipedcli.runs.calibrate import evaluate_task
    from bipedcli.runs.stages import weights_and_inputs

    cfg = load_config(None, [], {"sim.duration_s": 6, "sweep.warmup_s": 8, "sweep.judge_s": 1.5,
                                 "sweep.progress_window_s": 1.0, "sweep.force_max_n": 12, "sweep.coarse_step_n": 3,
                                 "sweep.resolution_n": 0.5, "sweep.phase_step_rad": 2.0, "sweep.bracket": "neighbour"})
    w, _ = weights_and_inputs(None, cfg)
    rows = []
    real = sweep.run_series

    def recording(*a):
        rows.append(real(*a))
        return rows[-1]

    monkeypatch.setattr(sweep, "run_series", recording)
    out = evaluate_task(cfg.model_dump_json(), w.model_dump_json(), ["step_period_s", "fwd_reset_max_n"], 3.0)
    assert len(rows) == 4 and rows[0]["bracket_from_n"] is None  # 4 phases, forward, with resetting
    assert all(r["bracket_from_n"] == abs(p["max_force_n"]) for p, r in zip(rows, rows[1:]))
    assert out["trials"] == sum(r["n_trials"] for r in rows) and out["unpushed_survives"] == {"phase_reset": True}
