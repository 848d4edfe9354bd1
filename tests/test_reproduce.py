"""`biped reproduce`: unchanged stages are skipped; a cached stage is verified by the sha256 of its files; a damaged
one is recomputed."""

import json
import shutil

import pytest
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.experiments.stability.floquet import FLOQUET_FILES
from bipedcli.experiments.stability.prc import GSN_FILES, PRC_FILES
from bipedcli.infra.errors import BipedError
from bipedcli.infra.outputs import sha256_file
from bipedcli.runs.records import is_current
from bipedcli.runs.stages import LEARN_FILES, SWEEP_FILES, WALK_FILES
from bipedcli.runs.stumble_stage import STUMBLE_FILES

pytestmark = pytest.mark.slow  # end-to-end studies/reproduce runs: the full suite, not the fast tier

runner = CliRunner()
FAST = ["--quick", "--set", "sim.duration_s=6", "--set", "sweep.phase_step_rad=3.0", "--set", "sweep.warmup_s=8",
        "--set", "sweep.judge_s=1.5", "--set", "sweep.progress_window_s=1.0", "--set", "sweep.min_progress_m=0.2",
        "--set", "sweep.force_max_n=4", "--set", "sweep.coarse_step_n=1", "--set", "sweep.resolution_n=0.5",
        "--set", "stumble.force_max_n=4", "--set", "stumble.coarse_step_n=1", "--set", "stumble.resolution_n=0.5",
        "--workers", "2"]
STAGES = {"learn": LEARN_FILES, "walk_K0.2": WALK_FILES, "walk_K0.5": WALK_FILES, "walk_K0.8": WALK_FILES,
          "sweep": SWEEP_FILES, "stumble": STUMBLE_FILES, "floquet": FLOQUET_FILES, "prc": PRC_FILES,
          "gsn": GSN_FILES}


def reproduce(out):
    res = runner.invoke(app, ["reproduce", *FAST, "--out", str(out)])
    assert res.exit_code == 0, res.output
    return res.output


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep") / "out"
    assert reproduce(out).count("computed") == len(STAGES)
    return out


@pytest.fixture
def copy(done, tmp_path):
    return shutil.copytree(done, tmp_path / "out", symlinks=True)


def test_reproduce_skips_unchanged_stages(done, copy):
    """The chain (learn, 3 walks, sweep, floquet, prc, gsn) runs once (``done``: every stage computed), then only
    the report is rebuilt; a changed walk key re-runs the walks only."""
    page = (done / "report" / "report.html").read_text()
    assert "Stability (the paper&#x27;s future work)" in page or "Stability (the paper's future work)" in page
    assert reproduce(copy).count("up to date") == len(STAGES)
    res = runner.invoke(app, ["reproduce", *FAST, "--set", "sim.duration_s=5", "--out", str(copy)])
    assert res.exit_code == 0, res.output
    assert "learn      up to date" in res.output and res.output.count("walk K=") == 3
    for stage in ("sweep", "stumble", "floquet", "prc", "gsn"):
        assert f"{stage:<10} up to date" in res.output


def test_each_stage_records_the_sha256_of_its_files(done):
    for name, required in STAGES.items():
        rec = json.loads((done / name / "stage.json").read_text())
        for f in required:
            assert rec["sha256"][f] == sha256_file(done / name / f), (name, f)
    assert not [p for p in done.iterdir() if ".tmp-" in p.name or ".old-" in p.name]


def test_quick_analyses_leave_out_their_checks_and_say_so(done):
    """--quick: the Jacobian at eps only (no eps2 check), the PRC without its half-force pushes (no linearity), the walk check over 4 starts;
    the PRC reuses the Floquet analysis's fixed points (found once in the run)."""
    fq = json.loads((done / "floquet" / "floquet.json").read_text())
    assert fq["eps2"] is None and fq["settings"]["check_eps2"] is False
    walking = [c for c in fq["conditions"].values() if c.get("max_abs") is not None]
    assert walking and all(c["max_abs_eps2"] is None and c["multipliers_abs_eps2"] == [] for c in walking)
    checked = fq["conditions"]["phase_reset"]["walk_decay"]  # the walk check over 4 starts, its error said
    assert fq["settings"]["walk_check_starts"] == 4 and checked["starts"] == 4 and checked["decay_se"] > 0
    prc = json.loads((done / "prc" / "prc.json").read_text())
    assert prc["half_push"] is False and prc["fixed_points_s"] < 0.5
    assert all(c.get("linearity_rel_error") is None for c in prc["conditions"].values())


def test_a_truncated_weight_file_is_recomputed_not_up_to_date(copy):
    """Issue 9: reproduce used to call learn/ with a truncated weights.json "up to date" and then fail."""
    w = copy / "learn" / "weights.json"
    good = w.read_bytes()
    w.write_bytes(good[: len(good) // 2])
    out = reproduce(copy)
    assert "learn      computed" in out
    json.loads(w.read_text())  # whole again
    assert out.count("up to date") == len(STAGES) - 1  # learning is deterministic: the later stages keep their inputs


def test_a_damaged_walk_is_recomputed_alone(copy):
    ts = copy / "walk_K0.5" / "timeseries.parquet"
    good = ts.read_bytes()
    ts.write_bytes(good[:1000])
    (copy / "walk_K0.8" / "filmstrip.png").unlink()
    out = reproduce(copy)
    assert "walk K=0.5 computed" in out and "walk K=0.8 computed" in out
    assert "walk K=0.2 up to date" in out and "learn      up to date" in out and "sweep      up to date" in out
    assert ts.read_bytes() == good  # the same config and weights walk the same


def test_a_stage_record_that_does_not_match_is_not_current(copy):
    folder = copy / "sweep"
    fp = json.loads((folder / "stage.json").read_text())["fingerprint"]
    assert is_current(folder, fp, SWEEP_FILES)
    (folder / "sweep.png").write_bytes(b"\x89PNG\r\n\x1a\n other picture")
    assert not is_current(folder, fp, SWEEP_FILES)
    (folder / "stage.json").write_text("{trunc")
    assert not is_current(folder, fp, SWEEP_FILES)


def test_reproduce_refuses_a_file_as_out_before_computing(tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    res = runner.invoke(app, ["reproduce", *FAST, "--out", str(f)])
    assert res.exit_code == 2 and "exists and is not a folder" in res.output and "computed" not in res.output
    from bipedcli.runs.reproduce import reproduce as run
    from bipedcli.settings.config import load_config

    with pytest.raises(BipedError, match=r"cannot create output folder .*f/x: .*f is not a folder"):
        run(load_config(), f / "x", 1)  # f/x: its parent is a file


def test_ctrl_c_while_the_stages_run_side_by_side_ends_at_once_and_leaves_no_worker(tmp_path):
    """The walks, the sweep and the Floquet analysis run in threads on one pool: Ctrl-C (or a failing stage) stops
    the pool and the command, not just the thread it reached; every stage folder is a finished set or absent."""
    import os
    import signal
    import subprocess
    import sys
    import time

    import psutil

    out = tmp_path / "r"
    proc = subprocess.Popen([sys.executable, "-m", "bipedcli.cli", "reproduce", "--quick", "--workers", "2",
                             "--out", str(out)], stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "MUJOCO_GL": "egl"})
    deadline = time.monotonic() + 240
    children = []
    while time.monotonic() < deadline and not (out / "learn" / "weights.json").is_file():
        time.sleep(0.2)
    time.sleep(3.0)  # the walks, the sweep and the fixed-point search are running
    children = psutil.Process(proc.pid).children(recursive=True)
    assert len(children) >= 2  # the pool's workers
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and err.strip().splitlines()[-1] == "error: interrupted", err
    assert "Traceback" not in err
    gone, alive = psutil.wait_procs(children, timeout=10)
    assert not alive
    for d in out.iterdir():
        if not d.is_dir() or d.name not in STAGES:
            continue
        if (d / "stage.json").is_file():  # a stage that finished: its whole set
            assert is_current(d, json.loads((d / "stage.json").read_text())["fingerprint"], STAGES[d.name]), d
        else:  # an interrupted sweep keeps its resumable store, nothing else
            assert d.name == "sweep" and {p.name for p in d.iterdir()} <= {"series", "store.json"}, d
