"""Promises under faults, second round: symbolic links at lock paths, user files that look like debris,
names that escape their folder, inputs that are not regular files, huge grids, values out of reach."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from bipedcli.cli import app
from bipedcli.errors import BipedError
from bipedcli.outputs import clean_stale, folder_lock, is_debris, lock_path, write_set

runner = CliRunner()


def dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def one_line_error(res, *needles):
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and len(res.output.strip().splitlines()) == 1, res.output
    for n in needles:
        assert n in res.output, res.output


# --------------------------------------------------------------------------- 1. lock paths
def test_a_lock_path_that_is_a_symbolic_link_is_refused_and_its_target_untouched(tmp_path):
    out = tmp_path / "out"
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    lock_path(out).symlink_to(victim)
    with pytest.raises(BipedError, match="is a symbolic link"):
        with folder_lock(out, "aaaa"):
            pass
    assert victim.read_text() == "precious"
    lock_path(out).unlink()
    lock_path(out).symlink_to(tmp_path / "elsewhere" / "created")  # dangling
    (tmp_path / "elsewhere").mkdir()
    with pytest.raises(BipedError, match="is a symbolic link"):
        with folder_lock(out, "aaaa"):
            pass
    assert not (tmp_path / "elsewhere" / "created").exists()


def test_a_lock_path_that_is_not_a_regular_file_is_refused(tmp_path):
    out = tmp_path / "out"
    os.mkfifo(lock_path(out))
    with pytest.raises(BipedError, match="not a regular file"):
        with folder_lock(out, "aaaa"):
            pass
    os.unlink(lock_path(out))
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    os.link(victim, lock_path(out))  # a hard link to a user's file
    with pytest.raises(BipedError, match="other hard links"):
        with folder_lock(out, "aaaa"):
            pass
    assert victim.read_text() == "precious"


def test_a_command_with_a_linked_lock_says_one_line(tmp_path):
    out = tmp_path / "learn"
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    lock_path(out).symlink_to(victim)
    res = runner.invoke(app, ["learn", "--out", str(out)])
    one_line_error(res, "symbolic link")
    assert victim.read_text() == "precious" and not out.exists()


def test_the_lock_parent_is_not_created_through_a_dangling_link(tmp_path):
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    with pytest.raises(BipedError):
        with folder_lock(tmp_path / "link" / "sub" / "out", "aaaa"):
            pass
    assert not (tmp_path / "nowhere").exists()


# --------------------------------------------------------------------------- 2. only our own debris
def test_user_files_that_look_like_temporaries_are_never_removed(tmp_path):
    out = tmp_path / "out"
    (out / "series").mkdir(parents=True)
    dead = dead_pid()
    user = [".notes.v2.tmp", ".a.b.tmp", f".x.{dead}-zz.tmp", f".x.{dead}-abcd.tmp"]
    for name in user:
        (out / name).write_text("the user's")
        (out / "series" / name).write_text("the user's")
        assert not is_debris(name)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / f".k.json.{dead}-0123abcd.tmp").write_text("in a folder series links to")
    ours = f".summary.json.{dead}-0123abcd.tmp"
    (out / ours).write_text("debris")
    (out / f".linked.{dead}-0123abcd.tmp").symlink_to(elsewhere / f".k.json.{dead}-0123abcd.tmp")
    assert is_debris(ours)
    clean_stale(out)
    assert sorted(p.name for p in out.iterdir()) == sorted(user + ["series", f".linked.{dead}-0123abcd.tmp"])
    assert sorted(p.name for p in (out / "series").iterdir()) == sorted(user)
    # a series folder that is a link to a user's folder: nothing in it is touched
    (out / "series2").symlink_to(elsewhere)
    os.rename(out / "series", out / "series.real")
    os.rename(out / "series2", out / "series")
    clean_stale(out)
    assert (elsewhere / f".k.json.{dead}-0123abcd.tmp").exists()


def test_a_write_over_a_folder_with_a_user_tmp_file_refuses_and_keeps_it(tmp_path):
    out = tmp_path / "out"
    write_set(out, {"a.json": "a"})
    (out / ".draft.final.tmp").write_text("the user's")
    with pytest.raises(BipedError, match="holds .draft.final.tmp, which is not an output of this command"):
        write_set(out, {"a.json": "b"})
    assert (out / ".draft.final.tmp").read_text() == "the user's" and (out / "a.json").read_text() == "a"


def test_a_staging_folder_of_a_dead_pid_that_is_a_link_is_not_followed(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "keep.txt").write_text("precious")
    (tmp_path / f".out.tmp-{dead_pid()}-0a0b0c0d").symlink_to(victim)
    clean_stale(out)
    assert (victim / "keep.txt").read_text() == "precious"


# --------------------------------------------------------------------------- 3. names that escape their folder
@pytest.mark.parametrize("name", ["../../../x", "a/b", "/tmp/x", ".hidden", "..", "x" * 101, "a b", "é"])
def test_a_study_or_calibration_name_that_is_not_one_plain_folder_name_is_refused(tmp_path, monkeypatch, name):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    study = work / "s.yaml"
    study.write_text(f"name: {json.dumps(name)}\nstages: [walk]\n")
    res = runner.invoke(app, ["study", str(study), "--workers", "1"])
    one_line_error(res, "name")
    calib = work / "c.yaml"
    calib.write_text(f"name: {json.dumps(name)}\nparameters: {{robot.boom_pitch_stiffness: [8, 14]}}\n"
                     f"targets: [step_period_s]\n")
    res = runner.invoke(app, ["calibrate", str(calib), "--workers", "1"])
    one_line_error(res, "name")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["work"]
    assert sorted(p.name for p in work.iterdir()) == ["c.yaml", "s.yaml"]


def test_plain_names_and_stems_pass(tmp_path):
    from bipedcli.calibrate import load_calibration
    from bipedcli.study import load_study

    p = tmp_path / "my-study_1.v2.yaml"
    p.write_text("stages: [walk]\n")
    assert load_study(p).name == "my-study_1.v2"
    p = tmp_path / ".hidden.yaml"  # a stem that is not a plain name: refused like a name
    p.write_text("stages: [walk]\n")
    with pytest.raises(BipedError, match="name"):
        load_study(p)
    p = tmp_path / "c.yaml"
    p.write_text("name: fit-1\nparameters: {robot.boom_pitch_stiffness: [8, 14]}\ntargets: [step_period_s]\n")
    assert load_calibration(p).name == "fit-1"
