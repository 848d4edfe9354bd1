"""`biped perturb stumble`: the swing foot held back, the force on the right body, a monotone bracket, the CLI's
table and figure, the report's section."""

import json

import numpy as np
import pandas as pd
import pytest
from conftest import bundled_weights
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.experiments import stumble as stb
from bipedcli.experiments import sweep
from bipedcli.report.data import discover
from bipedcli.report.report import build
from bipedcli.report.stumble import TITLE
from bipedcli.settings.config import load_config
from bipedcli.sim.loop import WalkSimulation

runner = CliRunner()
SMALL = ["--set", "sweep.phase_step_rad=3.0", "--set", "sweep.warmup_s=8", "--set", "sweep.judge_s=1.5",
         "--set", "sweep.progress_window_s=1.0", "--set", "sweep.min_progress_m=0.2",
         "--set", "stumble.force_max_n=6", "--set", "stumble.coarse_step_n=2", "--set", "stumble.resolution_n=0.5"]


def shows_title(page: str) -> bool:
    return TITLE in page or TITLE.replace("'", "&#x27;") in page


@pytest.fixture(scope="module")
def walking():
    """The default gait's snapshot and a simulation to fork trials from (the stumble's config)."""
    cfg = stb.stumble_config(load_config(None, ["sweep.warmup_s=8"]))
    w = bundled_weights(cfg)
    return cfg, w, WalkSimulation(cfg, w), sweep.make_snapshot(cfg, w)


@pytest.mark.parametrize("phase", [1.0, 4.0])
def test_the_swinging_foot_gets_the_force_and_is_in_the_air(walking, phase):
    cfg, w, sim, snap = walking
    stb._walk_to(sim, snap, phase, "phase_reset")
    touch = sim.bot.touch_forces()
    c = stb.begin(sim, -3.0)
    assert c.in_air and c.chosen_by == "contact"
    assert touch[c.leg] == 0.0 and touch[1 - c.leg] > 0.0  # the caught foot is off the ground, the other on it
    assert c.body == sim.m.geom_bodyid[sim.m.geom(sim.desc.legs[c.leg].foot).id]
    pushed = np.flatnonzero(np.abs(sim.d.xfrc_applied).sum(axis=1))
    assert pushed.tolist() == [c.body] and sim.d.xfrc_applied[c.body, 0] == -3.0
    site = sim.m.site(c.foot).id
    stb.hold(sim, c, 0.05)
    held_x = float(sim.d.site_xpos[site, 0])
    assert not np.any(sim.d.xfrc_applied)  # off after the hold
    stb._walk_to(sim, snap, phase, "phase_reset")  # the same 0.05 s without the force: the foot gets further
    sim.run(0.05)
    assert float(sim.d.site_xpos[site, 0]) > held_x + 1e-3


def test_the_reference_phase_chooses_when_both_feet_are_down(walking):
    cfg, w, sim, snap = walking
    stb._walk_to(sim, snap, 1.0, "phase_reset")
    sim.det.contact = [True, True]
    assert stb.swing_leg(sim) == (1, False, "reference phase")  # after a left strike (phi_ref - alpha < pi): right


def test_a_stronger_stumble_is_tolerated_less_or_equally(walking):
    """At one phase the survivals over rising forces are a prefix (no survivor above a failure), and a longer
    stumble is tolerated at most as much as a shorter one."""
    cfg, w, sim, snap = walking
    phase = 1.0
    ok = [stb.stumble_trial(sim, snap, cfg, phase, -f, "no_phase_reset") for f in (0.5, 1.0, 2.0, 3.0, 5.0, 8.0)]
    assert ok[0] and not ok[-1] and ok == sorted(ok, reverse=True)
    tolerated = {}
    for dur in (0.1, 0.2):
        c = cfg.model_copy(deep=True)
        c.stumble.duration_s = dur
        c = stb.stumble_config(c)
        f, monotonic, _, _ = sweep.search_force(lambda m: stb.stumble_trial(sim, snap, c, phase, -m, "phase_reset"), c)
        tolerated[dur] = f
    assert 0 < tolerated[0.2] <= tolerated[0.1] < c.sweep.force_max_n


def test_the_stumble_has_its_own_fingerprint():
    cfg = load_config()
    w = bundled_weights(cfg)
    longer = load_config(None, ["stumble.duration_s=0.2"])
    assert stb.fingerprint(cfg, w) != sweep.fingerprint(cfg, w)
    assert stb.fingerprint(longer, w) != stb.fingerprint(cfg, w)
    assert sweep.fingerprint(longer, w) == sweep.fingerprint(cfg, w)  # the push does not read stumble.*


@pytest.fixture(scope="module")
def stumbled(tmp_path_factory):
    root = tmp_path_factory.mktemp("stumble")
    res = runner.invoke(app, ["perturb", "stumble", *SMALL, "--workers", "2", "--out", str(root / "stumble")])
    assert res.exit_code == 0, res.output
    return root


@pytest.mark.slow  # an end-to-end sweep (the CLI's, on a coarse grid)
def test_the_cli_writes_the_table_and_figure(stumbled):
    out = stumbled / "stumble"
    df = pd.read_parquet(out / "stumble.parquet")
    assert len(df) == 3 * 2 and set(df["direction"]) == {"backward"} and (df["max_force_n"] <= 0).all()
    assert df["foot"].isin(["foot_l", "foot_r"]).all() and df["foot_in_air"].all()
    s = json.loads((out / "summary.json").read_text())
    assert s["kind"] == "stumble" and "score" not in s and s["body_weight_n"] == pytest.approx(1.96 * 9.81)
    assert np.allclose(df["max_force_bw"], df["max_force_n"] / s["body_weight_n"])
    assert set(s["tolerance"]) == {"phase_reset", "no_phase_reset"} and s["comparison"]["n_phases"] == 3
    assert (out / "stumble.png").read_bytes().startswith(b"\x89PNG") and not (out / "sweep.parquet").exists()
    again = runner.invoke(app, ["perturb", "stumble", *SMALL, "--out", str(out)])  # resumed: nothing to compute
    assert again.exit_code == 0 and "0 trials computed now" in again.output


def test_a_missing_push_folder_is_one_line(tmp_path):
    res = runner.invoke(app, ["perturb", "stumble", *SMALL, "--push", str(tmp_path / "nope"), "--out",
                              str(tmp_path / "s")])
    assert res.exit_code == 2 and "no push sweep there" in res.output and "Traceback" not in res.output
    assert not (tmp_path / "s").exists()


@pytest.mark.slow  # an end-to-end sweep (the CLI's, on a coarse grid)
def test_the_report_shows_the_stumble_section(stumbled):
    res = discover(stumbled)
    assert res.sweep is None and not res.skipped  # the stumble's folder is not taken for the push sweep
    page, files, data = build(stumbled)
    assert shows_title(page)
    assert "With against without phase resetting" in page and "stumble.png" in files
    rows = data["tables"]["stumble-1"]
    assert [r["condition"] for r in rows] == ["with phase resetting", "without phase resetting"]


@pytest.mark.slow  # an end-to-end sweep (the CLI's, on a coarse grid)
def test_a_damaged_stumble_table_is_skipped_with_its_reason(stumbled, tmp_path):
    import shutil

    root = shutil.copytree(stumbled, tmp_path / "res")
    table = root / "stumble" / "stumble.parquet"
    table.write_bytes(table.read_bytes()[:200])
    page, files, data = build(root)
    assert not shows_title(page) and "stumble.png" not in files
    assert any(s["folder"] == "stumble" and "unreadable" in s["reason"] for s in data["skipped"])


@pytest.mark.slow  # an end-to-end sweep (the CLI's, on a coarse grid)
def test_the_api_gives_the_clis_table(stumbled):
    """Same config, same numbers: api.stumble on one worker, the CLI on two."""
    from bipedcli import api

    cfg = load_config(None, [a for a in SMALL if a != "--set"])
    summary, df = api.stumble(bundled_weights(cfg), cfg, workers=1)
    cli = pd.read_parquet(stumbled / "stumble" / "stumble.parquet")
    pd.testing.assert_frame_equal(df.reset_index(drop=True), cli, check_dtype=False)
    assert summary["comparison"] == json.loads((stumbled / "stumble" / "summary.json").read_text())["comparison"]


def test_the_comparison_counts_phases_where_resetting_tolerates_more_less_or_the_same():
    """``Comparison.of``: phase by phase against the search's resolution; {} in summary.json without a common phase."""
    from bipedcli.experiments.stumble_summary import Comparison, comparison

    df = pd.DataFrame({"phase_rad": [0.0, 0.1, 0.2, 0.0, 0.1, 0.2], "phase_reset": [True] * 3 + [False] * 3,
                       "max_force_n": [-3.0, -1.0, -2.0, -1.0, -2.0, -2.04]})
    c = Comparison.of(df, resolution=0.05)
    assert (c.n_phases, c.phases_with_more, c.phases_with_less, c.phases_equal) == (3, 1, 1, 1)
    assert c.mean_with_n == pytest.approx(2.0) and c.ratio_of_means == pytest.approx(2.0 / (5.04 / 3))
    assert Comparison.of(df, resolution=0.0).phases_equal == 0
    assert comparison(df[df["phase_reset"]]) == {}
