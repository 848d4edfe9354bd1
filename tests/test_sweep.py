"""`biped perturb sweep`: force search, forked trials, resumable store, process pool vs Dask."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from conftest import disk_full
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.experiments.sweep import phases, search_force
from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import load_config

runner = CliRunner()
SMALL = ["--set", "sweep.phase_step_rad=2.0", "--set", "sweep.warmup_s=8", "--set", "sweep.judge_s=1.5",
         "--set", "sweep.progress_window_s=1.0", "--set", "sweep.min_progress_m=0.2", "--set", "sweep.force_max_n=12",
         "--set", "sweep.coarse_step_n=3", "--set", "sweep.resolution_n=0.5"]


def sweep(out, *extra):
    res = runner.invoke(app, ["perturb", "sweep", *SMALL, *extra, "--workers", "2", "--out", str(out)])
    assert res.exit_code == 0, res.output
    return json.loads((out / "summary.json").read_text()), pd.read_parquet(out / "sweep.parquet")


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """One fresh sweep of SMALL on two workers: (its folder, summary, table), computed once for the module. A test
    that needs a finished sweep of that config works on a copy of the folder (``copy_of``); a test that needs the
    table of that config compares with this one."""
    out = tmp_path_factory.mktemp("finished") / "sweep"
    s, df = sweep(out)
    return out, s, df


def copy_of(finished, dest: Path) -> Path:
    """A copy of the finished sweep's folder (its files, series/ and store.json) at ``dest``."""
    return shutil.copytree(finished[0], dest)


@pytest.fixture(scope="module")
def reference(finished):
    return finished[2]


def test_phase_grid_is_the_papers():
    p = phases(load_config())
    assert len(p) == 63 and p[0] == 0.0 and p[-1] == pytest.approx(6.2)


def test_force_search_finds_threshold_and_flags_non_monotonic():
    cfg = load_config(None, ["sweep.force_max_n=20", "sweep.coarse_step_n=2", "sweep.resolution_n=0.1",
                             "sweep.scan_past_failure=3"])
    f, mono, n, _ = search_force(lambda x: x <= 7.33, cfg)
    assert 7.23 <= f <= 7.33 and mono
    # survival returns at 10-12 N (another gait): flagged, threshold still the first failure's
    f, mono, _, _ = search_force(lambda x: x <= 5.0 or 10 <= x <= 12, cfg)
    assert 4.9 <= f <= 5.0 and not mono
    f, mono, _, _ = search_force(lambda x: True, cfg)
    assert f == 20 and mono


@pytest.mark.slow
def test_small_sweep_outputs_resume_and_determinism(tmp_path, finished):
    _, s, df = finished  # a fresh sweep
    a = copy_of(finished, tmp_path / "a")
    assert len(df) == 4 * 2 * 2 and list(df.columns)[:6] == ["phase_rad", "direction", "phase_reset",
                                                             "max_force_n", "monotonic", "n_trials"]
    assert (df.loc[df["direction"] == "forward", "max_force_n"] >= 0).all()
    assert (df.loc[df["direction"] == "backward", "max_force_n"] <= 0).all()
    assert s["trials_run"] > 0 and s["unpushed_survives"] == {"phase_reset": True, "no_phase_reset": True}
    # a fresh sweep computed every push of its table, and the unpushed checks are counted apart (issue 21)
    assert s["trials_run"] == s["trials_total"] and s["unpushed_checks_run"] == 2
    for key in ("phase_reset.forward", "no_phase_reset.backward"):
        assert {"max_force_n", "max_at_phase_rad", "min_force_n", "min_at_phase_rad"} <= set(s["results"][key])
    for name in ("sweep.png", "config.yaml"):
        assert (a / name).stat().st_size > 0
    # resume of a finished sweep computes nothing and keeps the table
    s2, df2 = sweep(a)
    assert s2["trials_run"] == 0
    pd.testing.assert_frame_equal(df, df2)
    # the same config elsewhere gives the identical table
    _, df3 = sweep(tmp_path / "b")
    pd.testing.assert_frame_equal(df, df3)
    # a changed config is refused, not mixed in
    res = runner.invoke(app, ["perturb", "sweep", *SMALL, "--set", "sweep.push_duration_s=0.2", "--out", str(a)])
    assert res.exit_code == 2 and "different config" in res.output


@pytest.mark.slow
def test_sigkill_then_resume_gives_the_same_table(tmp_path, reference):
    df_ref = reference
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "bipedcli", "perturb", "sweep", *SMALL, "--workers", "1", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    series = out / "series"
    deadline = time.time() + 120
    while time.time() < deadline:
        if series.exists() and len(list(series.glob("[0-9]*.json"))) >= 3:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    n_done = len(list(series.glob("[0-9]*.json")))
    assert 0 < n_done < 16
    # what is there is readable
    partial = pd.read_parquet(out / "sweep.parquet")
    assert 0 < len(partial) <= n_done
    s, df = sweep(out)
    assert 0 < s["trials_run"]
    pd.testing.assert_frame_equal(df, df_ref)


@pytest.mark.slow
def test_dask_cluster_gives_the_process_pool_table(tmp_path, reference):
    distributed = pytest.importorskip("distributed")
    df_pool = reference  # the process pool's table
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        res = runner.invoke(app, ["perturb", "sweep", *SMALL, "--scheduler", cluster.scheduler_address,
                                  "--out", str(tmp_path / "dask")])
    assert res.exit_code == 0, res.output
    df_dask = pd.read_parquet(tmp_path / "dask" / "sweep.parquet")
    pd.testing.assert_frame_equal(df_pool, df_dask)


@pytest.mark.slow
def test_a_store_without_finished_series_takes_a_new_config(tmp_path):
    """A sweep that failed before finishing any series does not lock its folder to its config."""
    out = tmp_path / "o"
    res = runner.invoke(app, ["perturb", "sweep", *SMALL, "--set", "pd.kp_knee=1", "--out", str(out)])
    assert res.exit_code == 2 and "fell during the sweep's warm-up" in res.output
    s, df = sweep(out)
    assert len(df) == 16 and s["trials_run"] > 0


@pytest.mark.slow
def test_unreachable_scheduler_is_a_clear_error(tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    from bipedcli.cli import common as cli

    monkeypatch.setattr(cli, "CONNECT_TIMEOUT_S", 2.0)  # nothing listens there: Dask retries until the limit
    res = runner.invoke(app, ["perturb", "sweep", *SMALL, "--scheduler", "tcp://127.0.0.1:9", "--out",
                              str(tmp_path / "o")])
    assert res.exit_code == 2 and "Dask scheduler" in res.output


# --------------------------------------------------------------------------- processes and the store (issue 9)
def descendants(pid: int) -> list[int]:
    """Live descendants of ``pid`` (the pool's workers, a fork server's included, and the resource tracker)."""
    import psutil

    try:
        return [p.pid for p in psutil.Process(pid).children(recursive=True) if p.status() != psutil.STATUS_ZOMBIE]
    except psutil.Error:
        return []


def pool_workers(pid: int) -> list[int]:
    """The command's pool workers: its live descendants but the fork server and the resource tracker."""
    import psutil

    out = []
    for w in descendants(pid):
        try:
            p = psutil.Process(w)
            cmd = " ".join(p.cmdline())
            if "resource_tracker" in cmd or (p.ppid() == pid and "forkserver" in cmd):
                continue
        except psutil.Error:
            continue
        out.append(w)
    return out


def alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def start_sweep(out, *extra, workers=2) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "bipedcli", "perturb", "sweep", *SMALL, *extra, "--workers", str(workers),
           "--out", str(out)]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)


def wait_for(cond, what, timeout=120.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        got = cond()
        if got:
            return got
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def assert_consistent(out):
    """A store a reader can trust: its fingerprint, every series parses and is of it, no debris anywhere."""
    fp = json.loads((out / "store.json").read_text())["fingerprint"]
    for p in (out / "series").iterdir():
        assert not p.name.startswith("."), p
        assert json.loads(p.read_text())["fingerprint"] == fp
    assert not [p for p in out.parent.iterdir() if ".tmp-" in p.name or ".old-" in p.name]


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGKILL], ids=lambda s: s.name)
def test_a_signal_to_the_sweep_ends_its_workers_too(tmp_path, reference, sig):
    """Issue 2: SIGTERM, SIGHUP or SIGKILL of the command (not its group) leaves no worker behind."""
    out = tmp_path / "s"
    proc = start_sweep(out)
    try:
        wait_for(lambda: len(pool_workers(proc.pid)) >= 2, "two workers")
        time.sleep(0.3)
        workers = descendants(proc.pid)
        proc.send_signal(sig)
        rc = proc.wait(30)
        gone = wait_for(lambda: not any(alive(w) for w in workers) or "gone", "the workers to end", timeout=5)
        assert gone
        _, err = proc.communicate(timeout=5)  # no worker holds the pipes open
    finally:
        if proc.poll() is None:
            proc.kill()
    assert rc == (-signal.SIGKILL if sig == signal.SIGKILL else 128 + sig)
    assert b"Traceback" not in err
    assert_consistent(out)
    s, df = sweep(out)
    assert s["trials_run"] > 0
    pd.testing.assert_frame_equal(df, reference)


@pytest.mark.slow
def test_a_second_sweep_of_another_config_is_refused_while_one_runs(tmp_path, reference):
    """Issue 1: two configs on one --out at once: the second is refused naming the first; the same config waits."""
    out = tmp_path / "s"
    proc = start_sweep(out, workers=1)
    try:
        lock = out.parent / ".s.lock"
        wait_for(lambda: lock.is_file() and lock.read_text().strip(), "the first sweep's lock")
        res = runner.invoke(app, ["perturb", "sweep", *SMALL, "--set", "sweep.push_duration_s=0.2", "--workers", "1",
                                  "--out", str(out)])
        assert res.exit_code == 2 and "Traceback" not in res.output
        assert f"in use with a different config by PID {proc.pid} (python -m bipedcli perturb sweep" in res.output
        assert res.output.rstrip().endswith("wait for it to finish or choose another --out")
        s, df = sweep(out)  # the same config waits for the first, then finds everything done
        assert proc.wait(120) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
    assert s["trials_run"] == 0
    pd.testing.assert_frame_equal(df, reference)
    assert_consistent(out)


@pytest.mark.slow
def test_a_mixed_store_is_refused_on_resume(tmp_path, finished):
    """Issue 1: a series of another config in the store is never taken into the table."""
    out = copy_of(finished, tmp_path / "s")
    p = sorted((out / "series").glob("[0-9]*.json"))[0]
    row = json.loads(p.read_text())
    row["fingerprint"] = "0123456789abcdef"
    p.write_text(json.dumps(row))
    res = runner.invoke(app, ["perturb", "sweep", *SMALL, "--workers", "2", "--out", str(out)])
    assert res.exit_code == 2 and "the store is mixed" in res.output and p.name in res.output


@pytest.mark.slow
def test_the_final_files_are_a_set_and_the_store_stays(tmp_path, finished):
    """Re-running a finished sweep swaps its files in whole; series/ and store.json carry over; debris goes."""
    out = copy_of(finished, tmp_path / "s")
    store = {p.name: p.read_bytes() for p in (out / "series").iterdir()}
    (out / ".sweep.parquet.999999-deadbeef.tmp").write_text("debris of a killed run")
    s, _ = sweep(out)
    assert s["trials_run"] == 0
    assert sorted(p.name for p in out.iterdir()) == ["config.yaml", "series", "store.json", "summary.json",
                                                     "sweep.parquet", "sweep.png"]
    assert {p.name: p.read_bytes() for p in (out / "series").iterdir()} == store


@pytest.mark.slow
def test_an_interrupted_sweep_cancels_its_executors_futures(tmp_path):
    """What a Dask client gets on exit: every future cancelled, so the cluster drops the rest. The executor
    runs the first two tasks it is given (the snapshot, then a series) and holds the others (as a busy cluster
    would): deterministic."""
    from concurrent.futures import Executor, Future

    from bipedcli.experiments.sweep import run_sweep
    from bipedcli.runs.stages import weights_and_inputs

    cfg = load_config(None, [a for a in SMALL if a != "--set"])
    w, _ = weights_and_inputs(None, cfg)
    submitted = []

    class FirstOnly(Executor):
        def submit(self, fn, *a, **k):
            f = Future()
            submitted.append(f)
            if len(submitted) <= 2:
                f.set_running_or_notify_cancel()
                f.set_result(fn(*a, **k))
            return f

    def stop(done, total, trials):
        if done:
            raise BipedError("stop")

    with pytest.raises(BipedError, match="stop"):
        run_sweep(cfg, w, tmp_path / "s", executor=FirstOnly(), progress=stop)
    # the snapshot, then each chain's first series at once (the neighbour bracket: 4 chains here), the first finished
    assert 5 <= len(submitted) <= 17
    assert all(f.done() and not f.cancelled() for f in submitted[:2])
    assert all(f.cancelled() for f in submitted[2:])  # every future still pending was cancelled
    assert len(list((tmp_path / "s" / "series").glob("[0-9]*.json"))) == 1


@pytest.mark.slow
def test_a_full_disk_at_the_end_keeps_the_finished_sweep(tmp_path, monkeypatch, finished):
    """ENOSPC while the final files are written: one line, exit 2, the previous files and the store intact."""
    out = copy_of(finished, tmp_path / "s")
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    disk_full(monkeypatch)
    res = runner.invoke(app, ["perturb", "sweep", *SMALL, "--workers", "2", "--out", str(out)])
    monkeypatch.undo()
    assert res.exit_code == 2 and "No space left on device" in res.output and "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert_consistent(out)


# --------------------------------------------------------------------------- issue 11, items 7 and 8
def test_a_bracket_from_the_neighbours_result_finds_the_same_threshold_in_fewer_trials():
    cfg = load_config(None, ["sweep.force_max_n=20", "sweep.coarse_step_n=2", "sweep.resolution_n=0.1",
                             "sweep.bracket=neighbour", "sweep.bracket_step_n=0.5"])
    for true in (0.03, 2.2, 7.33, 9.1, 13.97, 19.99):
        f0, mono0, n0, _ = search_force(lambda x: x <= true, cfg)
        for hint in (true - 0.3, true + 0.2, true + 1.4, 0.0):
            f, mono, n, _ = search_force(lambda x: x <= true, cfg, hint=max(hint, 0.0))
            assert mono and abs(f - f0) <= 0.1 + 1e-9 and true - 0.1 - 1e-9 <= f <= true, (true, hint, f, f0)
            if abs(hint - true) < 0.5:
                assert n < n0, (true, hint, n, n0)
    f, mono, _, _ = search_force(lambda x: True, cfg, hint=15.0)
    assert f == 20 and mono
    # a later survivor past the failure is still seen
    f, mono, _, _ = search_force(lambda x: x <= 5.0 or 7.5 <= x <= 9.5, cfg, hint=5.2)
    assert 4.9 <= f <= 5.0 and not mono


@pytest.mark.slow
def test_the_warm_up_walks_until_omega_has_converged_or_says_why_not():
    from bipedcli.experiments.sweep import make_snapshot
    from bipedcli.runs.stages import weights_and_inputs

    cfg = load_config(None, ["sweep.warmup_s=8", "sweep.warmup_tolerance=0.003"])
    w, _ = weights_and_inputs(None, cfg)
    _, info = make_snapshot(cfg, w, with_info=True)
    assert info["converged"] and info["omega_change_last_20_steps"] < 0.003 and info["warmup_s"] > 20
    cfg = load_config(None, ["sweep.warmup_s=8", "sweep.warmup_max_s=12", "sweep.warmup_tolerance=0.0001"])
    with pytest.raises(BipedError, match="did not converge.*warmup_max_s = 12"):
        make_snapshot(cfg, w)
    cfg = load_config(None, ["sweep.warmup_s=8", "sweep.warmup_tolerance=null"])
    assert make_snapshot(cfg, w, with_info=True)[1]["warmup_s"] == pytest.approx(8.0)
    with pytest.raises(BipedError, match="warmup_max_s"):
        load_config(None, ["sweep.warmup_s=30", "sweep.warmup_max_s=20"])


@pytest.mark.slow
def test_the_table_gives_the_phase_from_the_reset_point_too(finished):
    _, s, df = finished
    alpha = load_config().cpg.reset_offset_rad
    assert ((df["phase_from_reset_rad"] - (df["phase_rad"] - alpha) % (2 * 3.141592653589793)).abs() < 1e-9).all()
    assert s["warmup"]["converged"] and s["trials_per_series"] > 0 and s["bracket"] == load_config().sweep.bracket == "scan"
    assert "phase_from_reset_rad" in s["phase_axes"] and s["score"]["D"] is not None
