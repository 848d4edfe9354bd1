"""Output folders as sets, check_out before computing, folder locks, signals, debris of killed runs."""

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from conftest import disk_full
from typer.testing import CliRunner

from bipedcli.cli.app import app
from bipedcli.infra import outputs
from bipedcli.infra.errors import BipedError
from bipedcli.infra.outputs import (
    Terminated,
    check_out,
    clean_stale,
    folder_lock,
    lock_path,
    write_atomic,
    write_set,
)

runner = CliRunner()
ROOT = Path(__file__).resolve().parent.parent
WALK = ["summary.json", "config.yaml", "timeseries.parquet", "steps.parquet", "walk.rrd", "filmstrip.png"]


def entries(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.iterdir()}


def siblings(out: Path) -> list[str]:
    """What besides OUT and its lock file sits beside it (staging folders of a run)."""
    return sorted(p.name for p in out.parent.iterdir() if p.name not in (out.name, f".{out.name}.lock"))


def dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def python(code: str, **kw) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], env=env, **kw)


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    out = tmp_path_factory.mktemp("w") / "learn"
    res = runner.invoke(app, ["learn", "--out", str(out)])
    assert res.exit_code == 0, res.output
    return out / "weights.json"


@pytest.fixture(scope="module")
def walked(weights, tmp_path_factory):
    """A finished `biped walk --duration 3` on ``weights``, once for the module: the tests write over copies."""
    out = tmp_path_factory.mktemp("walked") / "walk"
    ok = runner.invoke(app, ["walk", "--weights", str(weights), "--duration", "3", "--out", str(out)])
    assert ok.exit_code == 0, ok.output
    return out


@pytest.fixture
def old_run(tmp_path):
    out = tmp_path / "out"
    write_set(out, {"a.json": "old a", "b.png": b"old b"}, known=["a.json", "b.png", "gone.txt"])
    return out


# --------------------------------------------------------------------------- sets
def test_a_set_replaces_the_old_one_whole(old_run):
    (old_run / "gone.txt").write_text("a file of an older run the new one does not write")
    write_set(old_run, {"a.json": "new a", "c.txt": "new c"}, known=["a.json", "b.png", "gone.txt"])
    assert entries(old_run) == {"a.json": b"new a", "c.txt": b"new c"}  # b.png and gone.txt did not survive
    assert siblings(old_run) == []  # nothing staged is left beside it


def test_the_exchange_fallback_is_a_set_too(old_run, monkeypatch):
    monkeypatch.setattr(outputs, "_exchange", lambda a, b: False)  # a filesystem without RENAME_EXCHANGE
    write_set(old_run, {"a.json": "new a"}, known=["a.json", "b.png"])
    assert entries(old_run) == {"a.json": b"new a"} and siblings(old_run) == []


def test_disk_full_is_one_line_and_the_old_run_stays(old_run, monkeypatch):
    before = entries(old_run)
    disk_full(monkeypatch)
    with pytest.raises(BipedError, match=r"cannot write .*out: No space left on device; the previous outputs"):
        write_set(old_run, {"a.json": "new a", "b.png": b"new b"})
    with pytest.raises(BipedError, match="No space left on device; the previous file is unchanged"):
        write_atomic(old_run / "a.json", "new a")
    monkeypatch.undo()
    assert entries(old_run) == before and siblings(old_run) == []


def test_a_failing_rename_keeps_the_old_file(old_run, monkeypatch):
    def full(a, b):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "replace", full)
    with pytest.raises(BipedError, match="No space left on device"):
        write_atomic(old_run / "a.json", "new")
    monkeypatch.undo()
    assert entries(old_run) == {"a.json": b"old a", "b.png": b"old b"}


def test_foreign_entries_are_refused_not_deleted(old_run):
    (old_run / "notes.txt").write_text("mine")
    with pytest.raises(BipedError, match=r"holds notes.txt, which is not an output of this command; nothing was"):
        write_set(old_run, {"a.json": "new"}, known=["a.json", "b.png"])
    assert (old_run / "notes.txt").read_text() == "mine" and (old_run / "a.json").read_text() == "old a"


def test_a_symlinked_out_keeps_its_link_and_dot_has_a_name(tmp_path, monkeypatch):
    real = tmp_path / "real"
    write_set(real, {"a.json": "old"})
    (tmp_path / "link").symlink_to(real)
    write_set(tmp_path / "link", {"a.json": "new"})
    assert (tmp_path / "link").is_symlink() and (real / "a.json").read_text() == "new"
    monkeypatch.chdir(tmp_path)
    write_set(Path("here"), {"a.json": "x"})
    monkeypatch.chdir(tmp_path / "here")
    write_set(Path("."), {"a.json": "y"})
    assert (tmp_path / "here" / "a.json").read_text() == "y"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["here", "link", "real"]  # nothing staged left beside


def test_keep_carries_the_store_over(tmp_path):
    out = tmp_path / "sweep"
    (out / "series").mkdir(parents=True)
    (out / "series" / "000_forward_phase_reset.json").write_text("{}")
    (out / "store.json").write_text("{}")
    (out / "summary.json").write_text("old")
    write_set(out, {"summary.json": "new"}, keep=("series", "store.json"))
    assert sorted(p.name for p in out.iterdir()) == ["series", "store.json", "summary.json"]
    assert (out / "series" / "000_forward_phase_reset.json").read_text() == "{}"
    assert (out / "summary.json").read_text() == "new"


def test_a_kill_in_the_write_phase_leaves_the_old_run_and_the_debris_is_removed(old_run):
    """Issue 3: SIGKILL halfway through writing a set; a reader sees the old run whole."""
    before = entries(old_run)
    proc = python(f"""
        import os, signal
        from bipedcli.infra import outputs
        n = [0]
        real = outputs._write_file
        def write(path, raw):
            n[0] += 1
            if n[0] == 2:
                os.kill(os.getpid(), signal.SIGKILL)
            real(path, raw)
        outputs._write_file = write
        outputs.write_set({str(old_run)!r}, {{"a.json": "new a", "b.png": b"new b", "c": b"c"}})
    """)
    assert proc.wait(60) == -signal.SIGKILL
    assert entries(old_run) == before
    left = siblings(old_run)
    assert len(left) == 1 and left[0].startswith(f".out.tmp-{proc.pid}-")
    write_set(old_run, {"a.json": "newer"}, known=["a.json", "b.png"])
    assert siblings(old_run) == [] and entries(old_run) == {"a.json": b"newer"}


def test_debris_of_killed_runs_is_recognised_by_name(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    dead, alive = dead_pid(), os.getpid()
    (tmp_path / f".out.tmp-{dead}-00ff").mkdir()
    (tmp_path / f".out.tmp-{alive}-00fe").mkdir()  # a live writer's: left alone
    (out / f".summary.json.{dead}-abcd1234.tmp").write_text("half")
    (out / ".summary.json.k3j_x8a.tmp").write_text("not our naming: a user's file, left alone")
    (out / "summary.json").write_text("finished")
    clean_stale(out)
    assert sorted(p.name for p in out.iterdir()) == [".summary.json.k3j_x8a.tmp", "summary.json"]
    assert siblings(out) == [f".out.tmp-{alive}-00fe"]


def test_a_half_done_fallback_swap_is_put_back(tmp_path):
    """Killed between OUT -> .OUT.old-PID-X and the staging folder -> OUT: the old run comes back."""
    old = tmp_path / f".out.old-{dead_pid()}-0a0b"
    old.mkdir()
    (old / "summary.json").write_text("previous run")
    clean_stale(tmp_path / "out")
    assert (tmp_path / "out" / "summary.json").read_text() == "previous run" and not old.exists()


# --------------------------------------------------------------------------- check_out
def test_check_out_refuses_what_cannot_hold_outputs(tmp_path, monkeypatch):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(BipedError, match="exists and is not a folder"):
        check_out(f)
    with pytest.raises(BipedError, match=r"cannot create output folder .*file/sub/out: .*file is not a folder"):
        check_out(f / "sub" / "out")
    (tmp_path / "o" / "summary.json").mkdir(parents=True)
    with pytest.raises(BipedError, match="summary.json is a folder where the output file summary.json should go"):
        check_out(tmp_path / "o", expect=WALK)
    deep = tmp_path / "a" / "b" / "c"
    assert check_out(deep) == deep and not (tmp_path / "a").exists()  # creates nothing
    monkeypatch.setattr(os, "access", lambda p, mode: Path(p) != tmp_path)
    with pytest.raises(BipedError, match=f"{tmp_path} is not writable"):
        check_out(tmp_path / "new")


@pytest.mark.slow
def test_walk_onto_an_existing_file_refuses_before_simulating(tmp_path, weights, monkeypatch):
    """Issue 10: `biped walk --duration 600 --out FILE` says no at once."""
    import bipedcli.experiments.walk

    def no(*a, **k):
        raise AssertionError("simulated before refusing")

    monkeypatch.setattr(bipedcli.experiments.walk, "run_walk", no)
    f = tmp_path / "file"
    f.write_text("x")
    res = runner.invoke(app, ["walk", "--weights", str(weights), "--duration", "600", "--out", str(f)])
    assert res.exit_code == 2 and "exists and is not a folder" in res.output and "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert f.read_text() == "x"


@pytest.mark.slow
def test_walk_over_an_older_run_disk_full_and_a_blocked_path(tmp_path, weights, walked, monkeypatch):
    """Issue 3: a new walk replaces the old one whole; a full disk or a folder in the way keeps it."""
    out = shutil.copytree(walked, tmp_path / "walk")  # the older run
    debris = f".summary.json.{dead_pid()}-0badf00d.tmp"
    (out / debris).write_text("debris of an older killed run")
    before = entries(out)
    disk_full(monkeypatch)
    res = runner.invoke(app, ["walk", "--weights", str(weights), "--duration", "2", "--out", str(out)])
    monkeypatch.undo()
    assert res.exit_code == 2 and "No space left on device" in res.output and "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1
    after = entries(out)
    after.pop(debris, None)  # debris may go, nothing else changes
    before.pop(debris)
    assert after == before and siblings(out) == []
    # a folder where summary.json should go: refused before simulating, nothing lost
    (out / "summary.json").unlink()
    (out / "summary.json").mkdir()
    res = runner.invoke(app, ["walk", "--weights", str(weights), "--duration", "2", "--out", str(out)])
    assert res.exit_code == 2 and "is a folder where the output file summary.json should go" in res.output
    assert (out / "timeseries.parquet").read_bytes() == before["timeseries.parquet"]
    (out / "summary.json").rmdir()
    # and a good run leaves exactly one walk's files: no debris, nothing of the old run beside
    ok = runner.invoke(app, ["walk", "--weights", str(weights), "--duration", "2", "--out", str(out)])
    assert ok.exit_code == 0, ok.output
    assert sorted(p.name for p in out.iterdir()) == sorted(set(WALK) | {"walk.png"})
    assert json.loads((out / "summary.json").read_text())["sim_time_s"] == pytest.approx(2.0, abs=0.01)
    assert (out / "timeseries.parquet").read_bytes() != before["timeseries.parquet"]


@pytest.mark.slow
def test_walk_killed_while_writing_over_an_older_run(tmp_path, weights, walked):
    """Issue 3 end to end: SIGKILL in the write phase of `biped walk`; the old run is whole, then cleaned."""
    out = shutil.copytree(walked, tmp_path / "walk")  # the older run
    before = entries(out)
    proc = python(f"""
        import os, signal
        from bipedcli.infra import outputs
        real = outputs._write_file
        def write(path, raw):
            if path.name == "timeseries.parquet":
                os.kill(os.getpid(), signal.SIGKILL)
            real(path, raw)
        outputs._write_file = write
        from bipedcli.cli.app import app
        app(["walk", "--weights", {str(weights)!r}, "--duration", "2", "--out", {str(out)!r}])
    """, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    assert proc.wait(120) == -signal.SIGKILL
    assert entries(out) == before  # the new summary.json is not beside the old timeseries.parquet
    assert len(siblings(out)) == 1
    ok = runner.invoke(app, ["walk", "--weights", str(weights), "--duration", "2", "--out", str(out)])
    assert ok.exit_code == 0, ok.output
    assert siblings(out) == [] and not [p for p in out.iterdir() if p.name.endswith(".tmp")]


# --------------------------------------------------------------------------- locks
HOLD = """
    import sys, time
    from bipedcli.infra.outputs import folder_lock
    with folder_lock({out!r}, {fp!r}):
        print("held", flush=True)
        time.sleep({hold})
"""


def holder(out: Path, fp: str, hold: float) -> subprocess.Popen:
    proc = python(HOLD.format(out=str(out), fp=fp, hold=hold), stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "held"
    return proc


def test_a_lock_of_another_config_is_refused_naming_its_holder(tmp_path):
    out = tmp_path / "out"
    proc = holder(out, "aaaa", 30)
    try:
        with pytest.raises(BipedError, match=rf"out is in use with a different config by PID {proc.pid} "
                                             r"\(python\S* -c .*\); wait for it to finish or choose another --out"):
            with folder_lock(out, "bbbb"):
                pass
    finally:
        proc.kill()
        proc.wait()


@pytest.mark.slow
def test_a_lock_of_the_same_config_waits(tmp_path):
    out = tmp_path / "out"
    proc = holder(out, "aaaa", 1.5)
    t0 = time.perf_counter()
    msgs = []
    with folder_lock(out, "aaaa", echo=msgs.append):
        waited = time.perf_counter() - t0
        assert json.loads(lock_path(out).read_text())["pid"] == os.getpid()
    assert proc.wait(10) == 0
    assert waited > 1.0 and msgs and f"waiting for PID {proc.pid}" in msgs[0]


def test_a_killed_holders_lock_is_taken_over(tmp_path):
    out = tmp_path / "out"
    proc = holder(out, "aaaa", 60)
    proc.kill()
    proc.wait()
    assert json.loads(lock_path(out).read_text())["pid"] == proc.pid  # its record is still there
    with folder_lock(out, "bbbb"):
        assert json.loads(lock_path(out).read_text())["pid"] == os.getpid()


def test_a_lock_kept_by_a_leftover_child_of_a_dead_holder_is_taken_over(tmp_path):
    """The holder is gone but a process it forked still has the descriptor (the flock stays): a new lock file."""
    out = tmp_path / "out"
    proc = python(f"""
        import os, sys, time
        from bipedcli.infra.outputs import folder_lock
        with folder_lock({str(out)!r}, "aaaa"):
            child = os.fork()
            if child == 0:
                time.sleep(30)
                os._exit(0)
            print(child, flush=True)
            os._exit(0)
    """, stdout=subprocess.PIPE, text=True)
    child = int(proc.stdout.readline())
    proc.wait()
    try:
        with folder_lock(out, "bbbb"):
            assert json.loads(lock_path(out).read_text())["pid"] == os.getpid()
    finally:
        os.kill(child, signal.SIGKILL)


def test_the_lock_is_reentrant_in_one_process(tmp_path):
    with folder_lock(tmp_path / "o", "aaaa"):
        with folder_lock(tmp_path / "o", "aaaa"):
            pass
        assert json.loads(lock_path(tmp_path / "o").read_text())["pid"] == os.getpid()
    assert lock_path(tmp_path / "o").read_text() == ""  # released


# --------------------------------------------------------------------------- signals
def test_sigterm_unwinds_and_exits_143():
    ran = []
    with pytest.raises(Terminated) as info:
        with outputs.terminate_on_signals():
            try:
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(5)
            finally:
                ran.append("finally")
    assert ran == ["finally"] and info.value.code == 143 and str(info.value) == "terminated by SIGTERM"
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # restored
