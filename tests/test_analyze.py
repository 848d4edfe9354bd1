"""`biped analyze` (bipedcli.experiments.analyze): the stride map, Floquet multipliers, PRC, GSN, the report's section."""

import json
import math

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.experiments.stability.forks import Runner
from bipedcli.experiments.stability.gaits import converged_gaits
from bipedcli.experiments.stability.options import (
    CONDITIONS,
    AnalyzeConfig,
    Condition,
    analyze_config,
    coordinates,
    left_out,
    parse_analyze_sets,
)
from bipedcli.experiments.stability.prc import (
    PRC_COLUMNS,
    asymptote,
    push_force,
    response,
)
from bipedcli.experiments.stability.walker import Walker
from bipedcli.infra.errors import BipedError
from bipedcli.report.stability import stability_html
from bipedcli.settings.config import load_config

runner = CliRunner()


@pytest.fixture(scope="module")
def setup():
    from bipedcli.experiments.stability.forks import Payload
    from bipedcli.runs.stages import weights_and_inputs

    cfg = load_config()
    w, _ = weights_and_inputs(None, cfg)
    acfg = AnalyzeConfig()
    local = Walker(cfg, w, acfg)
    with Runner(Payload.of(cfg, w, acfg), workers=1) as run:
        gaits = converged_gaits(cfg, w, acfg, run, local)
    return cfg, w, acfg, local, gaits


def test_settings_and_their_errors():
    rest, ours = parse_analyze_sets(["cpg.adaptation_gain=0.2", "analyze.eps=1e-7", "analyze.prc_strides=12"])
    assert rest == ["cpg.adaptation_gain=0.2"] and set(ours) == {"eps", "prc_strides"}
    a = analyze_config(ours)
    assert a.eps == 1e-7 and a.eps_second == pytest.approx(1e-8)
    for bad in ({"bogus": 1}, {"eps": float("inf")}, {"eps": 0.0}, {"prc_strides": 1}):
        with pytest.raises(BipedError, match="analyze"):
            analyze_config(bad)


def test_coordinates_and_what_is_left_out():
    pr, nr = coordinates(True, True), coordinates(False, False)
    assert len(pr) == len(nr) == 27 and len(set(pr)) == 27
    assert "omega_ref" in pr and "phi_ref" not in pr and "phi_ref" in nr and "omega_ref" not in nr
    assert "torso_x" not in pr and "torso_x" in left_out(True, True)
    assert "phi_ref" in left_out(True, True) and "omega_ref" in left_out(False, False)
    assert Condition.of("phase_reset").names == pr


@pytest.mark.slow
def test_fixed_points_and_the_map_is_the_continuous_fork(setup):
    cfg, w, acfg, local, gaits = setup
    for name in CONDITIONS:
        g = gaits[name]
        assert g.newton["converged"] and g.newton["residual"] < acfg.newton_tol
        # coordinates -> snapshot -> coordinates
        local.apply(g.tmpl, g.x, g.cond)
        local.start(local.sim.snapshot(), g.cond, g.tmpl.t_event, g.tmpl.phi_ref0)
        assert np.allclose(local.vector(), g.x, rtol=0, atol=1e-12)
        # the stride map iterated = one fork walking on
        x = g.x + 1e-5 * g.scale * np.linspace(-1, 1, g.x.size)
        cont = local.strides(g.tmpl, x, g.cond, 2)
        it = local.stride(g.tmpl, local.stride(g.tmpl, x, g.cond), g.cond)
        assert np.abs(cont[1] - it).max() < 1e-9
    assert local.unaligned == 0


@pytest.mark.slow
def test_the_map_does_not_see_the_step_grid(setup):
    """Moving the state along its own flow by a fraction of a step must leave the next section's state
    alone: the touchdowns are aligned to the grid, so no sawtooth of the 1 ms step remains (without the
    alignment it is 1e-2 rad/s in the knee velocities)."""
    cfg, w, acfg, local, gaits = setup
    g = gaits["no_phase_reset"]
    snap = local.apply(g.tmpl, g.x, g.cond)
    local.start(snap, g.cond, g.tmpl.t_event, g.tmpl.phi_ref0)
    xa = local.vector()
    local._fine_step()
    xdot = (local.vector() - xa) / local.dt
    base = local.stride(g.tmpl, g.x, g.cond)
    devs = [np.abs((local.stride(g.tmpl, g.x - th * xdot, g.cond) - base) / g.scale).max()
            for th in (1e-4, 2.5e-4, 4e-4, 7e-4)]
    assert max(devs) < 1e-3  # 5.6e-4 on the defaults' gait (2.5e-4 on the former ones); 1e-2 without the alignment


def test_asymptote_and_response():
    d = 1.0 - 0.5 * 0.8 ** np.arange(12)
    lim, corr = asymptote(d)
    assert lim == pytest.approx(1.0, abs=1e-12) and corr > 0
    assert asymptote(np.array([1.0, 1.0, 1.0, 1.0])) == (1.0, 0.0)  # converged: nothing to extrapolate
    ref = [("R", 0.4, 0.1), ("L", 0.8, 0.2), ("R", 1.2, 0.3), ("L", 1.6, 0.4)]
    pushed = [("R", 0.4, 0.1), ("L", 0.79, 0.21), ("R", 1.19, 0.31), ("L", 1.59, 0.41)]
    r = response(ref, pushed, 0.5, 0.1, 2 * math.pi / 0.8)
    assert r["phase_shift"] == pytest.approx(2 * math.pi / 0.8 * 0.01) and r["next"] == pytest.approx(r["phase_shift"])
    assert r["gsn"] == pytest.approx(math.sqrt(2 * 0.01 ** 2) / 0.1)
    assert math.isnan(response(ref, [("L", 0.4, 0.1)] + pushed[1:], 0.5, 0.1, 1.0)["gsn"])  # another gait


def test_push_force_from_a_sweep(tmp_path):
    a = AnalyzeConfig()
    assert push_force(a) == (0.5, "analyze.prc_default_force_n (no sweep given)")
    assert push_force(AnalyzeConfig(prc_force_n=0.3))[0] == 0.3
    (tmp_path / "summary.json").write_text(json.dumps({"results": {
        "phase_reset.forward": {"min_force_n": 2.2}, "phase_reset.backward": {"min_force_n": -1.0}}}))
    f, why = push_force(a, tmp_path)
    assert f == pytest.approx(0.1) and "1 N" in why
    with pytest.raises(BipedError, match="no sweep results"):
        push_force(a, tmp_path / "nothing")


@pytest.mark.slow
def test_floquet_command_on_the_defaults(tmp_path):
    out = tmp_path / "floquet"
    res = runner.invoke(app, ["analyze", "floquet", "--workers", "2", "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    r = json.loads((out / "floquet.json").read_text())
    assert set(r["conditions"]) == set(CONDITIONS)
    for name, c in r["conditions"].items():
        n = len(c["state_names"])
        assert len(c["multipliers_re"]) == len(c["multipliers_im"]) == len(c["eigenvectors"]) == n == 27
        assert c["stable"] == (c["max_abs"] < 1)
        assert abs(c["max_abs"] - c["max_abs_eps2"]) < 0.05 * c["max_abs"]
        assert c["selfcheck_rel_error"] < 0.10
        assert c["eigenvectors"][0]["dominant"] and c["eigenvectors"][0]["excited_by"]
        assert c["left_out"]["torso_x"]
    # the paper's claim as stability: with resetting the cycle is stable, and more so than without (on the defaults
    # the cycle without resetting is a fixed point with a multiplier above 1: a walk that drifts away from it)
    pr, nr = r["conditions"]["phase_reset"], r["conditions"]["no_phase_reset"]
    assert pr["stable"] and pr["max_abs"] < nr["max_abs"]
    # phase resetting: the slow mode is the frequency adaptation's
    assert r["conditions"]["phase_reset"]["eigenvectors"][0]["dominant"][0]["name"] == "omega_ref"
    # every fork's touchdowns aligned to the grid but (on the defaults) one of the analysis's thousands: the eps/eps2
    # and self-check asserts above say whether it mattered
    assert r["unaligned_touchdowns"] <= 2
    # checked against the walk itself (issue 17): a push's omega_ref deviation decays as the Jacobian predicts for
    # that same measurement (two real modes, 0.731 and 0.593, both move omega_ref: a rate fitted over the first
    # strides reads a little above |lambda| in the walk and in J^k alike)
    c = r["conditions"]["phase_reset"]
    d, a, p = c["walk_decay"], c["walk_agreement"], c["walk_decay_predicted"]
    assert d["strides"] >= 15 and d["fitted_strides"] >= 6 and 0 < d["decay_per_stride"] < 1
    assert a["difference"] == pytest.approx(abs(p["decay_per_stride"] - d["decay_per_stride"]))
    assert a["max_abs_difference"] == pytest.approx(abs(c["max_abs"] - d["decay_per_stride"]))
    # measured on the defaults: the mean of 16 walks 0.954 +- 0.025 (a 0.18 N push), its prediction 0.956,
    # max |lambda| 0.893; the walk's rate known well enough to see a difference of the tolerance (resolved)
    assert a["agrees"] and a["difference"] < a["max_abs_difference"]
    assert d["starts"] == 16 and d["resolved"] and 2 * d["decay_se"] <= a["tolerance"]
    assert a["walk_decay_se"] == d["decay_se"] and a["difference_in_se"] == pytest.approx(a["difference"] / d["decay_se"])
    assert (out / "floquet.png").read_bytes()[:4] == b"\x89PNG" and (out / "config.yaml").is_file()
    html, figs = stability_html(tmp_path)
    assert "Floquet multipliers" in html and 'src="stability_floquet.png"' in html and "stability_floquet.png" in figs
    assert "missing" in html and "prc.json" in html


@pytest.mark.slow
def test_prc_and_gsn_commands_on_a_coarse_grid(tmp_path):
    """On the spring-boom variant, where the CPG alone keeps the time without resetting (a null PRC); on the
    free-boom defaults a push leaves a lasting shift without resetting too."""
    opts = ["--config", "spring_boom.yaml", "--phase-step", "2.0", "--strides", "8", "--workers", "1"]
    res = runner.invoke(app, ["analyze", "prc", *opts, "--out", str(tmp_path / "prc")])
    assert res.exit_code == 0, res.output
    df = pd.read_parquet(tmp_path / "prc" / "prc.parquet")
    assert list(df.columns) == PRC_COLUMNS and len(df) == 4 * 2 * 2
    s = json.loads((tmp_path / "prc" / "prc.json").read_text())
    pr, nr = s["conditions"]["phase_reset"], s["conditions"]["no_phase_reset"]
    assert pr["linearity_rel_error"] < 0.2 and pr["max_abs_phase_shift_rad"] > 1e-3
    assert nr["linearity_rel_error"] is None and "null" in nr  # the CPG alone keeps the time
    fwd = df[(df.direction == "forward") & df.phase_reset]["phase_shift_rad"]
    assert (fwd > 0).all()  # a forward push brings the gait ahead
    # gsn from the same pushes; another force is refused
    res = runner.invoke(app, ["analyze", "gsn", *opts, "--prc", str(tmp_path / "prc"), "--out", str(tmp_path / "gsn")])
    assert res.exit_code == 0, res.output
    g = json.loads((tmp_path / "gsn" / "gsn.json").read_text())
    assert g["phase_reset"] > 0 and g["no_phase_reset"] > 0 and g["detail"]["phase_reset"]["linearity_rel_error"] < 0.2
    assert g["phase_reset"] == pytest.approx(s["gsn"]["phase_reset"])
    res = runner.invoke(app, ["analyze", "gsn", *opts, "--force", "0.3", "--prc", str(tmp_path / "prc"),
                              "--out", str(tmp_path / "gsn2")])
    assert res.exit_code == 2 and "another config" in res.output
    html, figs = stability_html(tmp_path)
    assert "Phase response curve" in html and "Gait sensitivity norm" in html and "stability_prc.png" in figs


def test_cli_refuses_bad_settings(tmp_path):
    for args in (["--set", "analyze.bogus=1"], ["--eps", "0"], ["--set", "analyze.eps=.inf"]):
        res = runner.invoke(app, ["analyze", "floquet", *args, "--out", str(tmp_path / "x")])
        assert res.exit_code == 2 and res.output.startswith("error: analyze."), res.output
        assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_the_multiplier_and_the_walks_decay_agree_on_the_spring_boom(tmp_path):
    """Where the map is smooth (the spring-boom variant): the dominant multiplier is the decay of a push in the
    plain walk within 0.05 (issue 17; 0.886 and 0.890 measured)."""
    out = tmp_path / "floquet"
    res = runner.invoke(app, ["analyze", "floquet", "--config", "spring_boom.yaml", "--workers", "2", "--out", str(out)])
    assert res.exit_code == 0, res.output
    c = json.loads((out / "floquet.json").read_text())["conditions"]["phase_reset"]
    assert c["walk_agreement"]["agrees"], (c["max_abs"], c["walk_decay"]["decay_per_stride"])


def test_floquet_command_says_why_a_walking_condition_has_no_multipliers(tmp_path, monkeypatch):
    """A condition that walks but whose self-check refused the multipliers (max_abs None, no eigenvectors) is one
    line with the reason, not a traceback (found on the defaults at cpg.reset_gain 0.75)."""
    from bipedcli.runs import analyses

    refused = {"walking": True, "max_abs": None, "eigenvectors": [], "error": "the self-check failed (relative "
               "error 0.754, more than analyze.selfcheck_max_error = 0.5)"}

    def fake_stage(cfg, w, out, **_):
        return {"conditions": {"phase_reset": refused}, "wall_time_s": 0.0, "workers": 1}

    monkeypatch.setattr(analyses, "floquet_stage", fake_stage)
    res = runner.invoke(app, ["analyze", "floquet", "--out", str(tmp_path / "f")])
    assert res.exit_code == 0, res.output
    assert "phase_reset     no multipliers: the self-check failed (relative error 0.754" in res.output
