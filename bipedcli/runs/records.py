"""Stage records: ``stage.json`` beside a stage's files holds the fingerprint of its config and inputs
and the sha256 of every file it wrote, so that a rerun skips a stage only when its files are
exactly the ones that stage wrote (``is_current``)."""

from __future__ import annotations

import json
from pathlib import Path

from bipedcli.infra.files import read_text
from bipedcli.infra.outputs import sha256_bytes, sha256_file, to_json

STAGE_FILE = "stage.json"


def is_current(out: Path, fp: str, required: list[str]) -> bool:
    """Does ``out`` hold a finished stage of fingerprint ``fp`` whose required files are those it wrote?"""
    try:
        rec = json.loads(read_text(Path(out) / STAGE_FILE))
    except (OSError, ValueError):
        return False
    if not isinstance(rec, dict) or rec.get("fingerprint") != fp:
        return False
    sha = rec.get("sha256")
    if not isinstance(sha, dict):
        return False
    return all(sha.get(f) and sha256_file(Path(out) / f) == sha[f] for f in required)


def with_record(files: dict, fp: str | None) -> dict:
    """``files`` plus, given a fingerprint, the stage record that ``is_current`` verifies."""
    if fp is not None:
        files = dict(files)
        files[STAGE_FILE] = to_json({"fingerprint": fp,
                                     "sha256": {n: sha256_bytes(d) for n, d in sorted(files.items())}})
    return files
