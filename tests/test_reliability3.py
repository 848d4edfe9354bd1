"""Promises under faults, third round (issue 29): folders inside --out that lead out of it, concurrent runs,
every file a robot model reads, models and weight files too large or not what the robot section says, the
stage options, the Python API, the viewer's input."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from bipedcli.cli.app import app

runner = CliRunner()
MODEL = Path(__file__).resolve().parents[1] / "models" / "biped5.xml"


def one_line_error(res, *needles):
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and len(res.output.strip().splitlines()) == 1, res.output
    for n in needles:
        assert n in res.output, res.output


def snapshot(folder: Path) -> dict:
    """Every entry under ``folder`` with its inode and content: what must not change."""
    out = {}
    for p in sorted(folder.rglob("*")):
        st = os.lstat(p)
        out[str(p.relative_to(folder))] = (st.st_ino, p.read_bytes() if p.is_file() else None)
    return out | {".": os.lstat(folder).st_ino}


# --------------------------------------------------------------------------- 1, 3. biped variants' folders
def test_variants_refuse_a_variant_folder_that_links_outside_out(tmp_path):
    out, outside = tmp_path / "out", tmp_path / "outside"
    outside.mkdir()
    (outside / "mine.txt").write_text("precious")
    out.mkdir()
    (out / "locked").symlink_to(outside)
    before = snapshot(outside)
    t0 = time.perf_counter()
    res = runner.invoke(app, ["variants", "--quick", "--seeds", "1", "--only", "locked", "--workers", "1",
                              "--out", str(out)])
    one_line_error(res, "symbolic link", "locked")
    assert time.perf_counter() - t0 < 5  # refused before anything is computed
    assert snapshot(outside) == before and sorted(p.name for p in tmp_path.iterdir()) == ["out", "outside"]


def test_variants_refuse_a_foreign_file_in_a_variant_folder_before_computing(tmp_path):
    out = tmp_path / "out"
    (out / "free").mkdir(parents=True)
    (out / "free" / "notes.txt").write_text("mine")
    t0 = time.perf_counter()
    res = runner.invoke(app, ["variants", "--quick", "--seeds", "1", "--only", "free", "--workers", "1",
                              "--out", str(out)])
    one_line_error(res, "notes.txt", "nothing was written")
    assert time.perf_counter() - t0 < 5
    assert sorted(p.name for p in (out / "free").iterdir()) == ["notes.txt"]
    (out / "free" / "notes.txt").unlink()
    (out / "free" / "sweep").mkdir()
    (out / "free" / "sweep" / "notes.txt").write_text("mine")
    res = runner.invoke(app, ["variants", "--quick", "--seeds", "1", "--only", "free", "--workers", "1",
                              "--out", str(out)])
    one_line_error(res, "notes.txt", "nothing was written")
    assert sorted(p.name for p in (out / "free" / "sweep").iterdir()) == ["notes.txt"]
