"""OpenSim / motion-capture ``.trc`` marker files: 3-D marker trajectories, read as the markers of ``demo.markers``.

The format: a tab-separated text file whose first line starts with ``PathFileType``, then a line of header
keys and one of their values (``DataRate``, ``NumFrames``, ``NumMarkers``, ``Units`` among them), a line
``Frame# Time NAME1 (tab tab) NAME2 ...`` naming each marker over its three columns, a line ``X1 Y1 Z1
X2 ...``, and one row per frame (an empty cell is a gap). Positions in ``Units`` (mm or m) become metres.
The time column is often rounded to 1 ms: frames are timed as ``(Frame# - first) / DataRate`` instead,
from the first row's time.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import open_regular

UNIT_SCALE = {"mm": 1e-3, "m": 1.0, "cm": 1e-2}
SHOW = 8


@dataclass
class TRCRecording:
    t: np.ndarray
    rate_hz: float
    units: str
    labels: list[str]
    points: dict[str, np.ndarray]  # name -> (n, 3) metres, NaN where missing


def looks_like_trc(head: list[str]) -> bool:
    return bool(head) and head[0].startswith("PathFileType")


def _split(line: str) -> list[str]:
    return line.rstrip("\r\n").split("\t")


def read_trc(path: Path, wanted: dict[str, str], optional: list[str] = ()) -> TRCRecording:
    """The markers ``wanted`` (name -> the config key naming it, for messages) and the ``optional`` ones present."""
    path = Path(path)
    with open_regular(path) as fh:
        lines = fh.read().decode("utf-8", errors="replace").splitlines()
    if len(lines) < 6 or not lines[0].startswith("PathFileType"):
        raise BipedError(f"{path}: not a TRC file (its first line must start with PathFileType)")
    keys, values = _split(lines[1]), _split(lines[2])
    head = dict(zip((k.strip() for k in keys), (v.strip() for v in values)))
    try:
        rate = float(head.get("DataRate") or head["CameraRate"])
    except (KeyError, ValueError):
        raise BipedError(f"{path}: the TRC header gives no DataRate") from None
    if not (np.isfinite(rate) and 0 < rate <= 1e5):
        raise BipedError(f"{path}: DataRate {rate:g} Hz is not a frame rate")
    units = head.get("Units", "").lower()
    if units not in UNIT_SCALE:
        raise BipedError(f"{path}: TRC Units '{head.get('Units', '')}'; only mm, cm or m are read")
    names_row = _split(lines[3])
    if len(names_row) < 3 or names_row[0].strip() != "Frame#":
        raise BipedError(f"{path}: the TRC marker line must start with 'Frame#  Time'")
    labels = [n.strip() for n in names_row[2::3] if n.strip()]
    col = {name: 2 + 3 * i for i, name in enumerate(labels)}
    missing = [f"'{n}' ({k})" for n, k in wanted.items() if n not in col]
    if missing:
        raise BipedError(f"{path}: no marker {missing[0]} in the TRC file; its markers: "
                         f"{', '.join(labels[:SHOW])}{', ...' if len(labels) > SHOW else ''}")
    rows = [_split(line) for line in lines[5:] if line.strip()]
    if not rows:
        raise BipedError(f"{path}: the TRC file holds no frames")
    take = list(wanted) + [n for n in optional if n in col]

    def num(cells: list[str], i: int) -> float:
        try:
            return float(cells[i]) if i < len(cells) and cells[i].strip() else np.nan
        except ValueError:
            raise BipedError(f"{path}: a TRC cell is not a number: {cells[i][:20]!r}") from None

    frame = np.array([num(r, 0) for r in rows])
    t0 = num(rows[0], 1)
    if not (np.all(np.isfinite(frame)) and np.all(np.diff(frame) > 0)):
        raise BipedError(f"{path}: the TRC Frame# column is not strictly increasing")
    t = (0.0 if not np.isfinite(t0) else t0) + (frame - frame[0]) / rate
    scale = UNIT_SCALE[units]
    points = {n: scale * np.array([[num(r, col[n] + k) for k in range(3)] for r in rows]) for n in take}
    return TRCRecording(t=t, rate_hz=rate, units=units, labels=labels, points=points)
