"""`biped study` (issue 11): study files, grids, caching by fingerprint, resume after kills, Dask."""

import json
import os
import random
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import load_config

pytestmark = pytest.mark.slow  # end-to-end studies/reproduce runs: the full suite, not the fast tier

runner = CliRunner()
ROOT = Path(__file__).resolve().parent.parent
# a push grid of 3 phases searched to 1 N: these tests are about the study's bookkeeping, not the numbers
TINY = ["sweep.phase_step_rad=3.0", "sweep.warmup_s=8", "sim.duration_s=6", "sweep.judge_s=1.5",
        "sweep.progress_window_s=1.0", "sweep.min_progress_m=0.2", "sweep.force_max_n=9", "sweep.coarse_step_n=3",
        "sweep.resolution_n=1", "sim.log_every=20"]
GRID = ["--set", "robot.boom.mass_x_kg=1.3,1.4", "--set", "cpg.adaptation_gain=0.5,0.8"]
# the grid's walks keep their summaries only (no recording, timeseries or figures: nothing here reads them)
SUMMARY = ["--walk-files", "summary"]


def tiny_sets():
    return [a for s in TINY for a in ("--set", s)]


def study(out, *extra, workers=2):
    res = runner.invoke(app, ["study", "--stages", "walk,sweep", *GRID, *tiny_sets(), *SUMMARY, *extra,
                              "--workers", str(workers), "--out", str(out), "--json", "-q"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout), pd.read_parquet(out / "study.parquet")


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "grid"
    s, df = study(out)
    return out, s, df


def test_a_grid_over_two_keys_has_one_row_per_point_with_the_metrics(reference):
    out, s, df = reference
    assert len(df) == 4 and s["points"] == 4
    assert sorted(zip(df["robot.boom.mass_x_kg"], df["cpg.adaptation_gain"])) == \
        [(1.3, 0.5), (1.3, 0.8), (1.4, 0.5), (1.4, 0.8)]
    for col in ["seed", "fell", "fall_time_s", "step_period_s", "step_period_cv", "omega_final_rad_s",
                "mean_speed_m_s", "fwd_reset_max_n", "fwd_reset_max_phase_rad", "fwd_reset_min_n",
                "fwd_reset_min_phase_rad", "bwd_reset_max_n", "bwd_reset_min_n", "fwd_no_reset_at_1.1_n", "D",
                "term_step_period_s", "term_fwd_no_reset_at_1.1_n"]:
        assert col in df, col
    assert df["D"].notna().all() and (df["D"] > 0).all()
    assert s["computed_now"]["walks_computed"] == 4 and s["computed_now"]["sweeps_computed"] == 4
    assert s["computed_now"]["learns_computed"] == 1  # no learn key varies: learned once
    assert (out / "study.png").stat().st_size > 0 and (out / "summary.json").is_file()
    # every point's stages are ordinary stage folders
    for fp in df["walk_fp"]:
        assert (out / "walks" / fp / "stage.json").is_file()
        assert sorted(p.name for p in (out / "walks" / fp).iterdir()) == ["config.yaml", "stage.json",
                                                                         "steps.parquet", "summary.json"]
    for fp in df["sweep_fp"]:
        sw = json.loads((out / "sweeps" / fp / "summary.json").read_text())
        assert sw["score"]["D"] is not None
        # as a sweep's (one sweep job): the unpushed checks counted, the trials' time within the sweep's wall time
        assert sw["unpushed_checks_run"] == 2 and sw["trials_run"] == sw["trials_total"] > 0
        assert 0 < sw["trial_wall_time_s"] < sw["wall_time_s"]


def test_a_rerun_computes_nothing_and_a_changed_study_is_refused(reference, tmp_path):
    out, _, df = reference
    s2, df2 = study(out)
    c = s2["computed_now"]
    assert c["walks_computed"] == c["sweeps_computed"] == c["trials_computed"] == 0
    assert c["walks_reused"] == 4 and c["sweeps_reused"] == 4
    pd.testing.assert_frame_equal(df, df2)
    res = runner.invoke(app, ["study", "--stages", "walk,sweep", "--set", "robot.boom.mass_x_kg=1.3,1.5",
                              "--set", "cpg.adaptation_gain=0.5,0.8", *tiny_sets(), *SUMMARY, "--out", str(out)])
    assert res.exit_code == 2 and "holds another study" in res.output


def test_equal_points_and_keys_a_stage_does_not_read_are_computed_once(tmp_path):
    # sweep.min_progress_m is not read by the walk: two points, one walk; a repeated value: one sweep
    out = tmp_path / "s"
    res = runner.invoke(app, ["study", "--stages", "walk,sweep", "--set", "sweep.min_progress_m=0.2,0.2,0.25",
                              *[a for s in TINY if not s.startswith("sweep.min_progress_m") for a in ("--set", s)],
                              "--workers", "2", "--out", str(out), "--json", "-q"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    df = pd.read_parquet(out / "study.parquet")
    assert len(df) == 3 and s["computed_now"]["walks_computed"] == 1 and s["computed_now"]["sweeps_computed"] == 2
    assert df.loc[0, "D"] == df.loc[1, "D"] and df["walk_fp"].nunique() == 1


def test_study_files_are_strict(tmp_path):
    from bipedcli.runs.study_design import load_study, make_points

    def write(text):
        p = tmp_path / "s.yaml"
        p.write_text(text)
        return p

    with pytest.raises(BipedError, match="unknown"):
        load_study(write("stages: [walk]\nbogus: 1\n"))
    with pytest.raises(BipedError, match="seeds"):
        load_study(write("design: {kind: grid, keys: {seed: [1, 2]}}\n"))
    with pytest.raises(BipedError, match="kind"):
        load_study(write("design: {kind: lattice, keys: {robot.foot_friction: [1]}}\n"))
    s = load_study(write("design: {kind: grid, keys: {robot.no_such_key: [1, 2]}}\n"))
    with pytest.raises(BipedError, match="study point 0.*no_such_key"):
        make_points(s)
    s = load_study(write("base: {sim.duration_s: 5}\ndesign: {kind: one_at_a_time, keys: {robot.foot_friction: "
                         "[0.5, 2], cpg.reset_offset_rad: [0]}}\nseeds: 2\n"))
    pts = make_points(s)
    assert len(pts) == (1 + 2 + 1) * 2 and [p.seed for p in pts[:2]] == [1, 2]
    assert pts[0].varied == "base" and pts[2].varied == "robot.foot_friction" and pts[0].cfg.sim.duration_s == 5
    s = load_study(write("design: {kind: random, bounds: {robot.foot_friction: [0.5, 2]}, n: 5, seed: 3, "
                         "log: [robot.foot_friction]}\n"))
    vals = [p.values["robot.foot_friction"] for p in make_points(s)]
    assert len(vals) == 5 and all(0.5 <= v <= 2 for v in vals)
    assert vals == [p.values["robot.foot_friction"] for p in make_points(s)]  # the design's seed fixes them
    # a section-valued key sets those keys of the section; {} changes nothing
    s = load_study(write("design: {kind: grid, keys: {cpg: [{}, {phase_reset: false, adaptation: false}]}}\n"))
    a, b = make_points(s)
    assert a.cfg.cpg.phase_reset and not b.cfg.cpg.phase_reset and b.cfg.cpg.reset_offset_rad == load_config().cpg.reset_offset_rad


@pytest.mark.parametrize("name", ["assumptions", "seeds", "gains"])
def test_the_bundled_studies_load(name):
    from bipedcli.runs.study_design import load_study, make_points

    pts = make_points(load_study(ROOT / "configs" / "studies" / f"{name}.yaml"))
    assert pts


def _finished(out):
    from bipedcli.runs.records import is_current
    from bipedcli.runs.stages import SWEEP_FILES, WALK_SUMMARY_FILES

    walks = [p.name for p in (out / "walks").iterdir() if is_current(p, p.name, WALK_SUMMARY_FILES)] \
        if (out / "walks").is_dir() else []
    sweeps = [p.name for p in (out / "sweeps").iterdir() if is_current(p, p.name, SWEEP_FILES)] \
        if (out / "sweeps").is_dir() else []
    return walks, sweeps


def test_killed_at_random_moments_then_rerun_gives_the_same_table(reference, tmp_path):
    _, _, df_ref = reference
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "bipedcli", "study", "--stages", "walk,sweep", *GRID, *tiny_sets(), *SUMMARY,
           "--workers", "2", "--out", str(out), "-q"]
    rng = random.Random(11)
    for delay in (rng.uniform(1.5, 3.0), rng.uniform(0.5, 4.0), rng.uniform(0.5, 4.0)):
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        if proc.poll() is not None:
            break
        proc.send_signal(signal.SIGKILL)  # the command only: its workers must die with it
        proc.wait()
    time.sleep(1.0)
    walks, sweeps = _finished(out)
    s, df = study(out)
    c = s["computed_now"]
    assert c["walks_reused"] == len(walks) and c["walks_computed"] == 4 - len(walks)
    assert c["sweeps_reused"] == len(sweeps) and c["sweeps_computed"] == 4 - len(sweeps)
    pd.testing.assert_frame_equal(df, df_ref)


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _listening(port: int) -> bool:
    with socket.socket() as s:
        return s.connect_ex(("127.0.0.1", port)) == 0


def test_a_dask_cluster_gives_the_same_table(reference, tmp_path):
    pytest.importorskip("distributed")
    _, _, df_ref = reference
    port = _free_port()
    bindir = Path(sys.executable).parent
    dask = str(bindir / "dask") if (bindir / "dask").exists() else "dask"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--dashboard-address", ":0"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              env=env, cwd=tmp_path)]
    try:
        deadline = time.monotonic() + 60
        while not _listening(port):  # the scheduler is up (the workers connect by themselves, the study waits)
            assert time.monotonic() < deadline and procs[0].poll() is None, "the dask scheduler did not start"
            time.sleep(0.1)
        procs.append(subprocess.Popen([dask, "worker", f"tcp://127.0.0.1:{port}", "--nworkers", "2", "--nthreads",
                                       "1", "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      env=env, cwd=tmp_path))
        s, df = study(tmp_path / "dask", "--scheduler", f"tcp://127.0.0.1:{port}")
        assert s["workers"].startswith("dask")
        pd.testing.assert_frame_equal(df, df_ref)
    finally:
        # the workers first, each waited for, then the scheduler: a worker whose scheduler is gone first waits
        # for it to come back (about 8 s) before it ends
        for p in reversed(procs):
            p.terminate()
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                p.kill()


def test_one_at_a_time_and_the_report_section(tmp_path):
    from bipedcli.report.studies import studies_html

    study = tmp_path / "oat.yaml"
    study.write_text("name: oat\ndescription: survival criterion\nbase: {" +
                     ", ".join(f"{k}: {v}" for k, v in (s.split("=") for s in TINY)) +
                     "}\nstages: [walk, sweep]\nwalk_files: summary\ndesign:\n  kind: one_at_a_time\n  keys:\n"
                     "    sweep.min_progress_m: [0.1, 0.3]\n")
    out = tmp_path / "results" / "oat"
    res = runner.invoke(app, ["study", str(study), "--workers", "2", "--out", str(out), "--json", "-q"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    df = pd.read_parquet(out / "study.parquet")
    assert list(df["varied"]) == ["base", "sweep.min_progress_m", "sweep.min_progress_m"]
    assert s["computed_now"]["walks_computed"] == 1 and "sweep.min_progress_m" in s["effects"]
    html, figs = studies_html(tmp_path / "results")
    assert "oat (oat): one assumption at a time" in html and "assumptions_oat.png" in figs and "study_oat.png" in figs
    assert all(f'src="{n}"' in html for n in figs)
    assert studies_html(tmp_path / "nothing") == ("", {})


def test_the_best_point_is_the_smallest_d_and_effects_only_for_one_at_a_time():
    """``runs.study_summary``: BestPoint by nanargmin of D (None when no D is finite); summary.json has
    ``effects`` only for a one-at-a-time design."""
    from types import SimpleNamespace

    import pandas as pd

    from bipedcli.runs.study_summary import BestPoint, StudySummary, Unique

    pts = [SimpleNamespace(values={"k": v}, seed=1) for v in (1, 2, 3)]
    df = pd.DataFrame({"D": [0.5, float("nan"), 0.2], "D_complete": [True, False, False],
                       "term_a": [0.1, float("nan"), 0.2], "term_b": [0.2, 0.1, float("nan")]})
    b = BestPoint.of(df, pts)
    assert (b.point, b.D, b.D_complete, b.D_terms, b.values) == (2, 0.2, False, 1, {"k": 3})
    assert BestPoint.of(df.assign(D=float("nan")), pts) is None
    s = StudySummary("s", None, "fp", ["walk"], "grid", ["k"], [1], 3, Unique(1, 3, 0), {}, 1.0, 0.5, 1, 0, 0, b, {})
    assert "effects" not in s.to_dict() and s.to_dict()["best_point"]["point"] == 2
    assert list(s.to_dict())[:3] == ["study", "description", "fingerprint"]
    s.effects = {"k": {}}
    assert s.to_dict()["effects"] == {"k": {}}
