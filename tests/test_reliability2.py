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
