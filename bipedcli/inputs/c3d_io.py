"""C3D motion-capture files: the points, analog channels and events a demonstration needs.

Read with the pure-Python ``c3d`` package. What this module knows of the format
(C3D.org, "The C3D File Format User Guide"):

- point labels are POINT:LABELS (then LABELS2, LABELS3, ... beyond 255 points),
  compared here stripped of whitespace; a label ``Subject:RSHO`` also answers to
  ``RSHO`` when no label is exactly ``RSHO`` and only one ends that way;
- POINT:UNITS gives the length unit (``mm`` or ``m`` are read; points come back in m);
- a point sample whose residual word is negative is invalid: it comes back as NaN;
- frame numbers start at 1: file frame ``i`` (0-based) is at time
  ``(first_frame - 1 + i) / POINT:RATE``, the clock of EVENT:TIMES;
- the analog rate is a whole multiple of the point rate (that many analog samples per frame);
- EVENT:LABELS, EVENT:CONTEXTS (e.g. Right, Left) and EVENT:TIMES (minutes, seconds)
  of the first EVENT:USED events (the header's own 18-event block is not read; an
  unreadable EVENT group is ignored with a note).

Every problem with the file is a :class:`~bipedcli.infra.errors.BipedError` of one line.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import c3d
import numpy as np

from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import open_regular

#: second byte of every C3D file (the header's "key")
C3D_MAGIC = 0x50
#: length units POINT:UNITS may name, in metres
UNIT_SCALE = {"mm": 1e-3, "millimeter": 1e-3, "millimeters": 1e-3, "millimetre": 1e-3, "millimetres": 1e-3,
              "m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0}
#: larger point coordinates (in m) are not positions in a gait lab
MAX_ABS_POSITION_M = 1e4
SHOW_LABELS = 8


def looks_like_c3d(path: Path) -> bool:
    """True if ``path`` starts with a C3D header (parameter-block pointer, then the key 0x50)."""
    try:
        with open_regular(path) as fh:
            head = fh.read(512)
    except OSError:
        return False
    return len(head) == 512 and head[1] == C3D_MAGIC and head[0] >= 2


@dataclass
class C3DRecording:
    """The requested points (m, NaN where invalid) and analog channels of one C3D file."""

    path: str
    rate_hz: float
    first_frame: int
    n_frames: int
    units: str
    labels: list[str]
    analog_labels: list[str]
    analog_rate_hz: float
    points: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (n_frames, 3)
    analog: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (n_frames * per_frame,)
    events: list[tuple[str, str, float]] = field(default_factory=list)  # (label, context, time s)
    notes: list[str] = field(default_factory=list)

    @property
    def t(self) -> np.ndarray:
        return (self.first_frame - 1 + np.arange(self.n_frames)) / self.rate_hz

    @property
    def analog_per_frame(self) -> int:
        return int(round(self.analog_rate_hz / self.rate_hz)) if self.analog_rate_hz > 0 else 0


def _first(labels: list[str]) -> str:
    if not labels:
        return "none"
    return ", ".join(labels[:SHOW_LABELS]) + (f", ... ({len(labels)} in all)" if len(labels) > SHOW_LABELS else "")


def find_label(labels: list[str], name: str) -> int | None:
    """Index of ``name`` among ``labels`` (stripped); else of the one label ``Prefix:name``; else None."""
    name = name.strip()
    exact = [i for i, lab in enumerate(labels) if lab == name]
    if exact:
        return exact[0]
    tail = [i for i, lab in enumerate(labels) if ":" in lab and lab.rsplit(":", 1)[1].strip() == name]
    return tail[0] if len(tail) == 1 else None


def _strings(param) -> list[str]:
    if param is None:
        return []
    arr = param.string_array
    return [str(s).strip() for s in np.ravel(arr)]


def _labels(reader, group: str, used: int) -> list[str]:
    """LABELS, LABELS2, LABELS3, ... of a group, as many as are used."""
    out = _strings(reader.get(f"{group}:LABELS"))
    k = 2
    while len(out) < used and reader.get(f"{group}:LABELS{k}") is not None:
        out += _strings(reader.get(f"{group}:LABELS{k}"))
        k += 1
    return out[:used]


def _events(reader) -> tuple[list[tuple[str, str, float]], list[str]]:
    if reader.get("EVENT") is None or reader.get("EVENT:TIMES") is None:
        return [], []
    try:
        labels = _strings(reader.get("EVENT:LABELS"))
        contexts = _strings(reader.get("EVENT:CONTEXTS"))
        times = np.asarray(reader.get("EVENT:TIMES").float_array, dtype=float).reshape(-1, 2)
        used_p = reader.get("EVENT:USED")
        used = int(used_p.int16_value) if used_p is not None and used_p.bytes else len(labels)
        seconds = times[:, 0] * 60.0 + times[:, 1]
        n = min(used, len(labels), len(seconds))
        contexts = contexts + [""] * (n - len(contexts))
        events = [(labels[i], contexts[i], float(seconds[i])) for i in range(n) if np.isfinite(seconds[i])]
        return events, []
    except (ValueError, TypeError, AssertionError, IndexError, AttributeError) as exc:
        return [], [f"EVENT group unreadable, ignored ({type(exc).__name__})"]


def foot_strikes(events: list[tuple[str, str, float]], side: str) -> np.ndarray:
    """Sorted times of the 'Foot Strike' events of ``side`` (label 'Foot Strike' and context ``side``,
    or label '<side> Foot Strike'; case, spaces and underscores do not matter)."""
    norm = lambda s: re.sub(r"[\s_]+", " ", s).strip().lower()  # noqa: E731
    side_n = norm(side)
    times = [t for lab, ctx, t in events
             if (norm(lab) == "foot strike" and norm(ctx) == side_n) or norm(lab) == f"{side_n} foot strike"]
    return np.array(sorted(times), dtype=float)


def _open_reader(fh, path: Path):
    try:
        return c3d.Reader(fh)
    except Exception as exc:  # the c3d package raises anything (asserts, struct errors) on a bad file
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise BipedError(f"{path}: not a readable C3D file ({msg})") from None


def _columns(path: Path, labels: list[str], a_labels: list[str], points: dict[str, str], optional_points,
             analog: dict[str, str]) -> tuple[dict[str, int], dict[str, int]]:
    """Where each wanted point and analog channel is in the file (label -> column); one line naming a missing one."""
    idx: dict[str, int] = {}
    for name, key in points.items():
        i = find_label(labels, name)
        if i is None:
            raise BipedError(f"{path}: no point '{name}' ({key}) in the C3D file; its points: {_first(labels)}")
        idx[name] = i
    for name in optional_points:
        i = find_label(labels, name)
        if i is not None:
            idx[name] = i
    a_idx: dict[str, int] = {}
    for name, key in analog.items():
        i = find_label(a_labels, name)
        if i is None:
            have = f"its analog channels: {_first(a_labels)}" if a_labels else "it has no analog channels"
            raise BipedError(f"{path}: no analog channel '{name}' ({key}) in the C3D file; {have}")
        a_idx[name] = i
    return idx, a_idx


def read_c3d(path: Path, points: dict[str, str], optional_points: list[str] = (),
             analog: dict[str, str] | None = None) -> C3DRecording:
    """Read the ``points`` (label -> the config key that names it, for messages), the optional
    points that are present, and the ``analog`` channels (label -> config key)."""
    analog = analog or {}
    path = Path(path)
    with open_regular(path) as fh, warnings.catch_warnings(), np.errstate(all="ignore"):
        # the c3d package warns about harmless header details, and casts NaN residual words (they mark
        # the point invalid); errors that matter are checked below
        warnings.simplefilter("ignore")
        reader = _open_reader(fh, path)
        try:
            rate = float(reader.point_rate)
            n_used = int(reader.point_used)
            first = int(reader.first_frame)
            n_frames = int(reader.frame_count)
            scale = float(reader.point_scale)
            labels = _labels(reader, "POINT", n_used)
            a_used = int(reader.analog_used)
            a_rate = float(reader.analog_rate) if a_used else 0.0
            a_labels = _labels(reader, "ANALOG", a_used) if a_used else []
            units_p = reader.get("POINT:UNITS")
            units = units_p.string_value.strip() if units_p is not None else ""
            data_start = (int(reader.header.data_block) - 1) * 512
        except BipedError:
            raise
        except Exception as exc:
            raise BipedError(f"{path}: not a readable C3D file ({type(exc).__name__} in its parameters)") from None
        if not (np.isfinite(rate) and 0 < rate <= 1e5):
            raise BipedError(f"{path}: POINT:RATE is {rate:.4g} Hz, not a frame rate")
        if units.lower() not in UNIT_SCALE:
            raise BipedError(f"{path}: POINT:UNITS is '{units}'; only mm or m are read")
        per_frame = int(round(a_rate / rate)) if a_used else 0
        if a_used and (per_frame < 1 or abs(a_rate - per_frame * rate) > 1e-6 * a_rate):
            raise BipedError(f"{path}: the analog rate {a_rate:.4g} Hz is not a whole multiple of the point "
                             f"rate {rate:.4g} Hz")
        frame_bytes = 4 * n_used * (4 if scale < 0 else 2) + a_used * per_frame * (4 if scale < 0 else 2)
        size = path.stat().st_size
        if n_frames < 1 or n_frames * frame_bytes > size - data_start + 512:
            raise BipedError(f"{path}: the C3D header announces {n_frames} frames, more than the file holds "
                             "(truncated file?)")

        idx, a_idx = _columns(path, labels, a_labels, points, optional_points, analog)
        names, cols = list(idx), np.array(list(idx.values()), dtype=int)
        a_names, a_cols = list(a_idx), np.array(list(a_idx.values()), dtype=int)
        xyz = np.full((n_frames, len(cols), 3), np.nan)
        ana = np.full((len(a_cols), n_frames * max(per_frame, 1)), np.nan)
        count = 0
        try:
            for k, (_, pts, an) in enumerate(reader.read_frames(copy=False, check_nan=True)):
                if k >= n_frames:
                    break
                sel = pts[cols]
                ok = sel[:, 3] >= 0
                xyz[k, ok] = sel[ok, :3]
                if len(a_cols):
                    ana[:, k * per_frame:(k + 1) * per_frame] = np.asarray(an, dtype=float)[a_cols]
                count = k + 1
        except Exception as exc:
            raise BipedError(f"{path}: C3D frame data unreadable ({type(exc).__name__} at frame {count + 1})") from None
        if count < n_frames:
            raise BipedError(f"{path}: truncated C3D file: {count} of {n_frames} frames")
        events, notes = _events(reader)

    xyz *= UNIT_SCALE[units.lower()]
    big = np.isfinite(xyz) & (np.abs(np.where(np.isfinite(xyz), xyz, 0.0)) > MAX_ABS_POSITION_M)
    if big.any():
        f, p, _ = np.argwhere(big)[0]
        raise BipedError(f"{path}: point '{names[p]}' at frame {first + f} has a coordinate of "
                         f"{np.nanmax(np.abs(xyz[f, p])):.4g} m: not a marker position")
    if len(a_cols) and not np.all(np.isfinite(ana)):
        bad = a_names[int(np.argwhere(~np.isfinite(ana))[0][0])]
        raise BipedError(f"{path}: analog channel '{bad}' holds non-finite values")
    return C3DRecording(path=str(path), rate_hz=rate, first_frame=first, n_frames=n_frames, units=units,
                        labels=labels, analog_labels=a_labels, analog_rate_hz=a_rate,
                        points={n: xyz[:, j] for j, n in enumerate(names)},
                        analog={n: ana[j] for j, n in enumerate(a_names)}, events=events, notes=notes)
