"""Reading a walking demonstration (right hip, knee and, when the file has it, ankle; sagittal plane).

Five formats of human walking are read as they come from the lab, the user converts nothing, and a sixth is a
walk of the robot itself (the paper's Section 6):

- ``csv``: the canonical table ``time_s, hip_flexion_deg, knee_flexion_deg`` and optionally
  ``ankle_dorsiflexion_deg`` (or ``ankle_flexion_deg``; dorsiflexion positive);
- ``mot``: OpenSim motion and storage files (``.mot``, ``.sto``) (``hip_flexion_r``, ``knee_angle_r`` with flexion
  negative, optionally ``ankle_angle_r``: OpenSim's ankle angle is dorsiflexion positive, 0 = foot perpendicular
  to the tibia, so ``demo.mot.ankle_sign`` is 1), header ending in ``endheader``; its ``inDegrees`` line sets the
  units;
- ``markers``: sagittal marker tables like Moore et al. (2015), X forward and Y up;
- ``trc``: OpenSim's marker files (``bipedcli.inputs.trc``): the markers named in ``demo.markers``, projected
  on the sagittal plane of ``demo.trc.forward_axis`` and ``demo.trc.vertical_axis`` (OpenSim: X forward,
  Y up); heel strikes from the heel marker;
- ``c3d``: C3D motion capture (``bipedcli.inputs.c3d_io``): the points named in
  ``demo.markers``, projected on the sagittal plane of ``demo.c3d.forward_axis`` and
  ``demo.c3d.vertical_axis``; invalid points (negative residual) are gaps like NaN;
  heel strikes from the analog channel ``demo.c3d.vertical_force``, else from the
  file's 'Foot Strike' events of ``demo.c3d.side``, else kinematic;
- ``walk``: a walk of the robot (``bipedcli.inputs.robot_walk``): ``biped walk``'s output folder, its
  timeseries.parquet, or the same tables as CSV (the bundled ``demos/robot_walk/``): leg ``demo.walk.leg``'s
  measured joint angles, phase 0 at the heel strikes the walk measured (steps.parquet), from ``demo.walk.from_s``.

Marker positions become angles one way for both marker formats (:func:`sagittal_angles`):
segment angle phi = atan2(d_forward, -d_up) of each proximal-to-distal vector;
hip = phi(thigh) - phi(trunk), knee = phi(thigh) - phi(shank), and when the heel and toe markers are there
ankle = phi(foot) - phi(shank) - pi/2 (foot = heel -> toe marker, shank = knee -> ankle marker): 0 = foot
perpendicular to the shank, dorsiflexion (toes towards the shin) positive.

The ankle is optional everywhere: a file without it (no ankle column, no toe marker) is read as hip and knee
only, and an ankle whose gaps cannot be filled, or that does not move, is dropped with a note.

A vertical force is sign-normalised: force plates often report -Fz (the reaction
on the plate, or a lab frame with z down), so when its largest magnitude is
negative the channel is negated; heel strike is then where the load rises
through ``demo.markers.force_threshold`` of its peak.

Then the recording is checked (finite, sane magnitudes, strictly increasing time
without holes longer than ``demo.max_gap_s``, at least ``MIN_SAMPLES_PER_CYCLE``
samples in the shortest gait period considered, angles plausible for their
units), put on a uniform grid, short NaN gaps are interpolated (long ones
refused) and an optional zero-phase low-pass filter is applied. Angles are in
radians, flexion positive. Bad input is one line of :class:`BipedError`; numpy
never gets to print a warning.
"""

from __future__ import annotations

import csv
import hashlib
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import check_input, open_regular
from bipedcli.inputs import c3d_io
from bipedcli.inputs.robot_walk import looks_like_walk, read_walk, table_path
from bipedcli.inputs.trc import looks_like_trc, read_trc
from bipedcli.settings.config import AngleColumns, DemoConfig, MarkerColumns, PeriodConfig

MIN_SAMPLES = 20
#: the sampling rate must give this many samples in the shortest gait period considered
MIN_SAMPLES_PER_CYCLE = 20
#: shortest gait period considered when the caller does not say (``period.min_period_s``'s default)
DEFAULT_MIN_PERIOD_S: float = PeriodConfig.model_fields["min_period_s"].default
#: larger |time| is no time in seconds (Unix time is 1.7e9)
MAX_ABS_TIME_S = 1e10
#: larger |coordinate| in a marker table is no marker position, in any length unit
MAX_ABS_POSITION = 1e6
#: larger |force| (N) is no ground reaction
MAX_ABS_FORCE_N = 1e7
#: angles stated in radians must stay within +-2 pi and span at most this much
MAX_RANGE_RAD = 3.0
#: a median knee flexion below this (deg) means a mirrored sagittal plane
MIN_MEDIAN_KNEE_DEG = -5.0
_PARSE_ERRORS = (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, ValueError, csv.Error)


@dataclass
class Demonstration:
    """A demonstration on a uniform time grid (angles in rad, flexion positive; ankle dorsiflexion positive)."""

    t: np.ndarray
    hip: np.ndarray
    knee: np.ndarray
    path: str = ""
    sha256: str = ""
    format: str = ""
    #: optional event channels: heel forward of the hip (m), vertical force under the foot (N, load positive)
    heel_forward: np.ndarray | None = None
    vertical_force: np.ndarray | None = None
    #: heel strikes recorded in the file (C3D 'Foot Strike' events), s on the clock of ``t``
    heel_strike_times: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)
    #: ankle dorsiflexion (rad), None when the file has no ankle
    ankle: np.ndarray | None = None

    @property
    def rate_hz(self) -> float:
        return 1.0 / float(self.t[1] - self.t[0])

    @property
    def duration_s(self) -> float:
        return float(self.t[-1] - self.t[0])


@dataclass
class RawRecording:
    """What a reader returns: the file's own time base, angles in rad (NaN = gap), optional channels."""

    t: np.ndarray
    hip: np.ndarray
    knee: np.ndarray
    heel: np.ndarray | None = None
    force: np.ndarray | None = None
    strikes: np.ndarray | None = None
    hip_name: str = "hip angle"
    knee_name: str = "knee angle"
    notes: list[str] = field(default_factory=list)
    #: ankle dorsiflexion (rad, NaN = gap), None when the file has none
    ankle: np.ndarray | None = None
    ankle_name: str = "ankle angle"


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open_regular(path) as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


# --------------------------------------------------------------------------- format sniffing
def _head(path: Path, n: int = 60) -> list[str]:
    try:
        with open_regular(path, "r", encoding="utf-8") as fh:
            return [line for _, line in zip(range(n), fh)]
    except UnicodeDecodeError:
        raise BipedError(f"{path}: not a text file (unknown demonstration format)") from None


def detect_format(path: Path, cfg: DemoConfig) -> str:
    """Pick csv | mot | markers | c3d | trc | walk from the extension and the header (a C3D or parquet file is
    never read as text)."""
    if cfg.format != "auto":
        return cfg.format
    suffix = path.suffix.lower()
    if suffix == ".c3d":
        return "c3d"
    if suffix == ".parquet":
        return "walk"
    try:
        head = _head(path)
    except BipedError:
        if c3d_io.looks_like_c3d(path):
            return "c3d"
        raise
    if not head:
        raise BipedError(f"{path}: file is empty")
    if suffix == ".trc" or looks_like_trc(head):
        return "trc"
    if looks_like_walk(path, head):
        return "walk"
    if suffix in (".mot", ".sto") or any(line.strip().lower() == "endheader" for line in head):
        return "mot"
    first = head[0].lstrip("%").replace(",", " ").split()
    if cfg.markers.time_column in first and cfg.markers.trunk + cfg.markers.x_suffix in first:
        return "markers"
    if cfg.csv.time_column in first or suffix == ".csv":
        return "csv"
    raise BipedError(
        f"{path}: unknown demonstration format (expected a CSV with '{cfg.csv.time_column}', "
        f"an OpenSim .mot, a marker table with '{cfg.markers.time_column}' or a .c3d file); set demo.format")


# --------------------------------------------------------------------------- value checks
def _first_bad(mask: np.ndarray) -> int:
    return int(np.argmax(mask))


def _check_magnitude(x: np.ndarray, limit: float, name: str, what: str, path: Path) -> None:
    """Refuse +-inf and |x| > limit (NaN is a gap, checked later)."""
    inf = np.isinf(x)
    if inf.any():
        raise BipedError(f"{path}: {name} is infinite at data row {_first_bad(inf) + 1}")
    big = np.abs(np.where(np.isnan(x), 0.0, x)) > limit
    if big.any():
        i = _first_bad(big)
        raise BipedError(f"{path}: {name} is {x[i]:.4g} at data row {i + 1}: not {what}")


def _check_angle_units(x: np.ndarray, name: str, units: str, hint: str, path: Path) -> None:
    """Angles implausible for their stated units are refused with a hint to the units setting."""
    _check_magnitude(x, np.inf, f"column '{name}'", "", path)
    finite = x[np.isfinite(x)]
    if not finite.size:
        return
    peak = float(np.max(np.abs(finite)))
    if units == "rad":
        if peak > 2 * np.pi:
            raise BipedError(f"{path}: column '{name}' reaches {peak:.4g} but its units are radians: not a joint "
                             f"angle in radians; degrees? ({hint})")
        span = float(np.ptp(finite))
        if span > MAX_RANGE_RAD:
            raise BipedError(f"{path}: column '{name}' spans {span:.4g} rad ({np.rad2deg(span):.4g} deg), more than "
                             f"{MAX_RANGE_RAD:g} rad: not a joint angle in radians; degrees? ({hint})")
    else:
        if peak > 360:
            raise BipedError(f"{path}: column '{name}' reaches {peak:.4g}: not a joint angle in degrees")
        span = float(np.ptp(finite))
        if span < 2 * np.pi and peak <= np.pi:
            raise BipedError(f"{path}: column '{name}' spans only {span:.4g} units: it looks like radians, "
                             f"not degrees ({hint})")


# --------------------------------------------------------------------------- readers
def _require(columns, names: list[str], path: Path, what: str) -> None:
    missing = [n for n in names if n not in columns]
    if missing:
        have = ", ".join(map(str, list(columns)[:8])) + (", ..." if len(columns) > 8 else "")
        raise BipedError(f"{path}: missing {what} column '{missing[0]}' (found: {have})")
    dup = [n for n in names if list(columns).count(n) > 1]
    if dup:
        raise BipedError(f"{path}: column '{dup[0]}' appears more than once")


def _numeric(df: pd.DataFrame, path: Path) -> pd.DataFrame:
    try:
        return df.apply(pd.to_numeric, errors="raise").astype(float)
    except (ValueError, TypeError, OverflowError) as exc:
        raise BipedError(f"{path}: non-numeric value in the table ({str(exc).splitlines()[0]})") from None


def _read_table(path: Path, what: str, **kwargs) -> pd.DataFrame:
    """``pandas.read_csv`` with its warnings kept from the user and its errors as one line."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return pd.read_csv(path, **kwargs)
    except _PARSE_ERRORS as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise BipedError(f"{path}: cannot parse {what} ({msg})") from None


def ankle_column(columns, cols: AngleColumns) -> str | None:
    """The first of ``cols.ankle_column``'s names among ``columns``; None = no ankle."""
    names = [cols.ankle_column] if isinstance(cols.ankle_column, str) else list(cols.ankle_column or [])
    return next((n for n in names if n in columns), None)


def _angle_table(df: pd.DataFrame, cols: AngleColumns, path: Path, hint: dict[str, str]) -> RawRecording:
    df.columns = [str(c).strip() for c in df.columns]
    _require(df.columns, [cols.time_column, cols.hip_column, cols.knee_column], path, "angle")
    ankle = ankle_column(df.columns, cols)
    joints = [(cols.hip_column, cols.hip_sign), (cols.knee_column, cols.knee_sign)]
    if ankle is not None:
        _require(df.columns, [ankle], path, "angle")
        joints.append((ankle, cols.ankle_sign))
    df = _numeric(df[[cols.time_column] + [name for name, _ in joints]], path)
    t = df[cols.time_column].to_numpy()
    out = []
    for name, sign in joints:
        x = df[name].to_numpy()
        _check_angle_units(x, name, cols.units, hint[cols.units], path)
        x = sign * x
        out.append(np.deg2rad(x) if cols.units == "deg" else x)
    return RawRecording(t=t, hip=out[0], knee=out[1], hip_name=cols.hip_column, knee_name=cols.knee_column,
                        ankle=out[2] if ankle is not None else None, ankle_name=ankle or "ankle angle")


def read_csv(path: Path, cfg: DemoConfig) -> RawRecording:
    df = _read_table(path, "as CSV")
    return _angle_table(df, cfg.csv, path, {"deg": "set demo.csv.units=rad if so",
                                            "rad": "set demo.csv.units=deg if so"})


def read_mot(path: Path, cfg: DemoConfig) -> RawRecording:
    lines = _head(path, 200)
    end = next((i for i, line in enumerate(lines) if line.strip().lower() == "endheader"), None)
    if end is None:
        raise BipedError(f"{path}: OpenSim file without an 'endheader' line")
    cols = cfg.mot
    hint = {"deg": "set demo.mot.units=rad if so", "rad": "set demo.mot.units=deg if so"}
    for line in lines[:end]:
        if line.strip().lower().startswith("indegrees="):
            said = line.strip().split("=", 1)[1].strip()
            in_deg = said.lower() == "yes"
            cols = cols.model_copy(update={"units": "deg" if in_deg else "rad"})
            hint = {u: f"the header says inDegrees={said}, which overrides demo.mot.units: correct that line "
                       "if it is wrong" for u in ("deg", "rad")}
    df = _read_table(path, "the OpenSim table", sep="\t", skiprows=end + 1, skipinitialspace=True)
    return _angle_table(df, cols, path, hint)


def _segment_angle(prox: tuple[np.ndarray, np.ndarray], dist: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """phi = atan2(d_forward, -d_up) of the proximal-to-distal vector (0 = hanging straight down)."""
    return np.arctan2(dist[0] - prox[0], -(dist[1] - prox[1]))


def _wrap(x: np.ndarray) -> np.ndarray:
    return np.angle(np.exp(1j * x))


def sagittal_angles(pos: dict[str, tuple[np.ndarray, np.ndarray]]
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Hip and knee flexion (rad), the heel's forward distance from the hip and ankle dorsiflexion (rad),
    from sagittal (forward, up) positions of the markers ``trunk`` (shoulder), ``hip``, ``knee``, ``ankle``
    and optionally ``heel`` and ``toe``; NaN positions give NaN.

    With phi(a -> b) = atan2(b_forward - a_forward, -(b_up - a_up)) (0 = hanging straight down, positive
    rotating forward), trunk = phi(hip -> shoulder) + pi, thigh = phi(hip -> knee), shank = phi(knee -> ankle),
    foot = phi(heel -> toe):

    - hip = thigh - trunk, knee = thigh - shank (flexion positive);
    - ankle = foot - shank - pi/2 (needs heel and toe, else None): 0 = the heel -> toe line perpendicular to
      the shank; positive = dorsiflexion (toes up towards the shin, or the shank tilted forward over a flat
      foot), negative = plantarflexion. A flat foot pointing forward has foot = pi/2, an upright shank
      shank = 0. All angles are wrapped to (-pi, pi].
    """
    trunk = _wrap(_segment_angle(pos["hip"], pos["trunk"]) + np.pi)  # hip -> shoulder points up: flip
    thigh = _segment_angle(pos["hip"], pos["knee"])
    shank = _segment_angle(pos["knee"], pos["ankle"])
    hip = _wrap(thigh - trunk)
    knee = _wrap(thigh - shank)
    heel = pos["heel"][0] - pos["hip"][0] if "heel" in pos else None
    ankle = None
    if "heel" in pos and "toe" in pos:
        ankle = _wrap(_segment_angle(pos["heel"], pos["toe"]) - shank - np.pi / 2)
    return hip, knee, heel, ankle


def read_markers(path: Path, cfg: DemoConfig) -> RawRecording:
    m: MarkerColumns = cfg.markers
    lines = _head(path, 1)
    if not lines:
        raise BipedError(f"{path}: file is empty")
    header = lines[0].lstrip("%").replace(",", " ").split()
    df = _read_table(path, "the marker table", sep=r"[\s,]+", skiprows=1, header=None, engine="python",
                     na_values=["NaN", "nan"])
    df = df.dropna(axis=1, how="all")
    if df.shape[1] != len(header):
        raise BipedError(f"{path}: header names {len(header)} columns but rows have {df.shape[1]}")
    df.columns = header
    roles = {"trunk": m.trunk, "hip": m.hip, "knee": m.knee, "ankle": m.ankle}
    for role, name in (("heel", m.heel), ("toe", m.toe)):
        if name and name + m.x_suffix in df.columns and name + m.y_suffix in df.columns:
            roles[role] = name
    coords = [mk + s for mk in roles.values() for s in (m.x_suffix, m.y_suffix)]
    _require(df.columns, [m.time_column] + coords, path, "marker")
    has_force = bool(m.vertical_force) and m.vertical_force in df.columns
    df = _numeric(df[[m.time_column] + coords + ([m.vertical_force] if has_force else [])], path)
    for c in coords:
        _check_magnitude(df[c].to_numpy(), MAX_ABS_POSITION, f"column '{c}'", "a marker position", path)
    force = None
    if has_force:
        force = df[m.vertical_force].to_numpy()
        _check_magnitude(force, MAX_ABS_FORCE_N, f"column '{m.vertical_force}'", "a force in N", path)
    pos = {role: (df[mk + m.x_suffix].to_numpy(), df[mk + m.y_suffix].to_numpy()) for role, mk in roles.items()}
    hip, knee, heel, ankle = sagittal_angles(pos)
    return RawRecording(t=df[m.time_column].to_numpy(), hip=hip, knee=knee, heel=heel, force=force, ankle=ankle,
                        ankle_name="ankle angle (markers)")


_AXES = {"x": 0, "y": 1, "z": 2}


def _axis(spec: str) -> tuple[int, float]:
    return _AXES[spec.lstrip("-")], (-1.0 if spec.startswith("-") else 1.0)


def to_point_rate(x: np.ndarray, per_frame: int) -> np.ndarray:
    """An analog channel (``per_frame`` samples per point frame) at the point rate: anti-aliased,
    zero-phase polyphase decimation, sample ``k`` at the time of point frame ``k``."""
    if per_frame <= 1:
        return np.asarray(x, float)
    from scipy.signal import resample_poly  # here, not at import: scipy.signal takes a second to import

    return resample_poly(np.asarray(x, float), 1, per_frame, padtype="line")


def _sagittal(path: Path, points: dict[str, np.ndarray], m: MarkerColumns, forward: str, vertical: str, key: str):
    """3-D points (name -> (n, 3)) of ``demo.markers``' names on the sagittal plane of the axes ``forward`` and
    ``vertical`` (``demo.<key>.forward_axis``/``vertical_axis``): the hip and knee angles, the heel's forward
    distance and the ankle angle (None without heel or toe; :func:`sagittal_angles`), checked for an up axis
    upside down and a forward axis backwards (one line naming the option to set)."""
    roles = {"trunk": m.trunk, "hip": m.hip, "knee": m.knee, "ankle": m.ankle}
    (fi, fs), (vi, vs) = _axis(forward), _axis(vertical)
    plane = {name: (fs * p[:, fi], vs * p[:, vi]) for name, p in points.items()}
    pos = {role: plane[name] for role, name in roles.items()}
    for role, name in (("heel", m.heel), ("toe", m.toe)):
        if name and name in plane:
            pos[role] = plane[name]
    up = pos["trunk"][1] - pos["ankle"][1]
    up = up[np.isfinite(up)]
    if up.size and np.median(up) < 0:
        raise BipedError(f"{path}: the trunk marker '{m.trunk}' is below the ankle marker '{m.ankle}' along "
                         f"demo.{key}.vertical_axis = {vertical}: is the lab's up axis "
                         f"{vertical[1:] if vertical.startswith('-') else '-' + vertical}?")
    hip, knee, heel, ankle = sagittal_angles(pos)
    k = knee[np.isfinite(knee)]
    if k.size and np.rad2deg(np.median(k)) < MIN_MEDIAN_KNEE_DEG:
        other = forward[1:] if forward.startswith("-") else "-" + forward
        raise BipedError(f"{path}: knee flexion is mostly negative (median {np.rad2deg(np.median(k)):.4g} deg) "
                         f"with demo.{key}.forward_axis = {forward}: does the subject walk along {other}? "
                         f"(set demo.{key}.forward_axis={other})")
    return hip, knee, heel, ankle


def _optional_markers(m: MarkerColumns) -> list[str]:
    return [name for name in (m.heel, m.toe) if name]


def read_c3d(path: Path, cfg: DemoConfig) -> RawRecording:
    m, c = cfg.markers, cfg.c3d
    roles = {"trunk": m.trunk, "hip": m.hip, "knee": m.knee, "ankle": m.ankle}
    required = {name: f"demo.markers.{role}" for role, name in roles.items()}
    analog = {c.vertical_force: "demo.c3d.vertical_force"} if c.vertical_force else None
    rec = c3d_io.read_c3d(path, required, _optional_markers(m), analog)
    hip, knee, heel, ankle = _sagittal(path, rec.points, m, c.forward_axis, c.vertical_axis, "c3d")
    force = to_point_rate(rec.analog[c.vertical_force], rec.analog_per_frame)[:rec.n_frames] if analog else None
    if force is not None:
        _check_magnitude(force, MAX_ABS_FORCE_N, f"analog channel '{c.vertical_force}'", "a force in N", path)
    strikes = c3d_io.foot_strikes(rec.events, c.side)
    return RawRecording(t=rec.t, hip=hip, knee=knee, heel=heel, force=force,
                        strikes=strikes if strikes.size else None, notes=list(rec.notes), ankle=ankle,
                        ankle_name="ankle angle (markers)")


def read_trc_file(path: Path, cfg: DemoConfig) -> RawRecording:
    """A ``.trc`` marker file: the markers of ``demo.markers`` on the plane of ``demo.trc``'s axes; heel strikes
    from the heel marker (a TRC file has no force channel)."""
    m, c = cfg.markers, cfg.trc
    roles = {"trunk": m.trunk, "hip": m.hip, "knee": m.knee, "ankle": m.ankle}
    rec = read_trc(path, {name: f"demo.markers.{role}" for role, name in roles.items()}, _optional_markers(m))
    hip, knee, heel, ankle = _sagittal(path, rec.points, m, c.forward_axis, c.vertical_axis, "trc")
    return RawRecording(t=rec.t, hip=hip, knee=knee, heel=heel, force=None, ankle=ankle,
                        ankle_name="ankle angle (markers)")


def read_walk_file(path: Path, cfg: DemoConfig) -> RawRecording:
    """A walk of the robot (``bipedcli.inputs.robot_walk``): leg ``demo.walk.leg``'s measured (``demo.walk.angles``)
    joint angles and its measured heel strikes (phase 0, as recorded), from ``demo.walk.from_s`` on."""
    rec = read_walk(path, cfg.walk.leg, cfg.walk.from_s, cfg.walk.angles)
    return RawRecording(t=rec.t, hip=rec.angles["hip"], knee=rec.angles["knee"], ankle=rec.angles.get("ankle"),
                        strikes=rec.strikes, hip_name=rec.columns["hip"], knee_name=rec.columns["knee"],
                        ankle_name=rec.columns.get("ankle", "ankle angle"))


READERS = {"csv": read_csv, "mot": read_mot, "markers": read_markers, "c3d": read_c3d, "trc": read_trc_file,
           "walk": read_walk_file}


# --------------------------------------------------------------------------- cleaning
def min_rate_hz(min_period_s: float) -> float:
    """Slowest sampling accepted: ``MIN_SAMPLES_PER_CYCLE`` samples in the shortest gait period considered."""
    return MIN_SAMPLES_PER_CYCLE / min_period_s


def _check_time(t: np.ndarray, path: Path, max_gap_s: float = np.inf,
                min_period_s: float = DEFAULT_MIN_PERIOD_S) -> None:
    if t.size < MIN_SAMPLES:
        raise BipedError(f"{path}: only {t.size} samples; a demonstration needs at least {MIN_SAMPLES}")
    bad = ~np.isfinite(t)
    if bad.any():
        raise BipedError(f"{path}: the time column has a missing or non-finite value at data row {_first_bad(bad) + 1}")
    _check_magnitude(t, MAX_ABS_TIME_S, "the time column", "a time in seconds", path)
    dt = np.diff(t)
    bad = dt <= 0
    if bad.any():
        i = _first_bad(bad) + 1
        raise BipedError(f"{path}: time is not strictly increasing at data row {i + 1} "
                         f"(t = {t[i]:.4g} s after {t[i - 1]:.4g} s)")
    step, duration = float(np.median(dt)), float(t[-1] - t[0])
    need = min_rate_hz(min_period_s)
    if 1.0 / step < need * (1 - 1e-3):  # a 50 Hz file with rounded times is 50 Hz
        if step >= 1 and 1000.0 / step >= need and duration >= 100:
            raise BipedError(f"{path}: the time column steps by {step:.4g} per sample over {duration:.4g}: it looks "
                             f"like milliseconds, not seconds (as seconds the rate would be {1 / step:.4g} Hz); "
                             "give the time in seconds")
        raise BipedError(f"{path}: sampled at {1 / step:.4g} Hz, too slow: the period band needs at least "
                         f"{need:.4g} Hz ({MIN_SAMPLES_PER_CYCLE} samples in period.min_period_s = {min_period_s:.4g} s)")
    hole = dt > max(max_gap_s, 1.5 * step) + 1e-9
    if hole.any():
        i = _first_bad(hole)
        raise BipedError(f"{path}: the time column jumps from {t[i]:.4g} s to {t[i + 1]:.4g} s, a gap of "
                         f"{dt[i]:.4g} s: too long to fill (demo.max_gap_s = {max_gap_s:.4g})")


def fill_gaps(t: np.ndarray, x: np.ndarray, max_gap_s: float, name: str, path: Path) -> np.ndarray:
    """Linear interpolation over NaN runs no longer than ``max_gap_s``; longer runs are refused."""
    bad = ~np.isfinite(x)
    if not bad.any():
        return x
    if bad.all():
        raise BipedError(f"{path}: {name} has no valid samples")
    edges = np.diff(np.concatenate([[0], bad.astype(int), [0]]))
    starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]
    for s, e in zip(starts, ends):
        t0 = t[s - 1] if s > 0 else t[s]
        t1 = t[e] if e < t.size else t[e - 1]
        if s == 0 or e == t.size or (t1 - t0) > max_gap_s + 1e-9:
            where = "at the start" if s == 0 else "at the end" if e == t.size else f"at t = {t[s]:.4g} s"
            raise BipedError(
                f"{path}: {name} has a gap of {e - s} missing samples ({t1 - t0:.4g} s) {where}, "
                f"too long to fill (demo.max_gap_s = {max_gap_s:.4g})")
    good = ~bad
    return np.interp(t, t[good], x[good])


def _optional_channel(t: np.ndarray, x: np.ndarray | None, max_gap_s: float, name: str, path: Path,
                      notes: list[str]) -> np.ndarray | None:
    """An optional event channel, gap-filled; dropped (with a note) when its gaps cannot be filled."""
    if x is None:
        return None
    if np.isfinite(x).sum() <= 0.9 * x.size:
        notes.append(f"{name}: under 90% valid samples, not used")
        return None
    try:
        return fill_gaps(t, x, max_gap_s, name, path)
    except BipedError as exc:
        notes.append(f"{name} not used: {str(exc).split(': ', 1)[-1]}")
        return None


def _optional_angle(t: np.ndarray, x: np.ndarray | None, max_gap_s: float, name: str, path: Path,
                    notes: list[str]) -> np.ndarray | None:
    """The ankle: gap-filled like hip and knee; dropped with a note when its gaps cannot be filled or it
    does not move (the file is then read as hip and knee only, as without an ankle)."""
    if x is None:
        return None
    if x.shape != t.shape:
        raise BipedError(f"{path}: {name} has {x.size} samples for {t.size} times")
    try:
        x = fill_gaps(t, x, max_gap_s, name, path)
    except BipedError as exc:
        notes.append(f"{name} not used: {str(exc).split(': ', 1)[-1]}")
        return None
    if np.ptp(x) < np.deg2rad(1.0):
        notes.append(f"{name} not used: constant (range {np.rad2deg(np.ptp(x)):.4g} deg)")
        return None
    return x


def orient_force(force: np.ndarray) -> np.ndarray:
    """The vertical force with the load positive: negated when its largest magnitude is negative
    (a plate reporting -Fz), so that heel strike is where it rises through a fraction of its peak."""
    return -force if -float(np.min(force)) > float(np.max(force)) else force


def lowpass(x: np.ndarray, rate_hz: float, cutoff_hz: float) -> np.ndarray:
    """4th-order zero-phase Butterworth low-pass."""
    if cutoff_hz >= 0.5 * rate_hz:
        return x
    from scipy.signal import butter, sosfiltfilt  # here, not at import: scipy.signal takes a second to import

    sos = butter(4, cutoff_hz, fs=rate_hz, output="sos")
    return sosfiltfilt(sos, x)


def _clean(path: Path, fmt: str, raw: RawRecording, cfg: DemoConfig, min_period_s: float) -> Demonstration:
    t = np.asarray(raw.t, dtype=float)
    _check_time(t, path, cfg.max_gap_s, min_period_s)
    if cfg.resample_hz and cfg.resample_hz < min_rate_hz(min_period_s):
        raise BipedError(f"demo.resample_hz = {cfg.resample_hz:.4g} Hz is too slow: the period band needs at least "
                         f"{min_rate_hz(min_period_s):.4g} Hz")
    for name, x in ((raw.hip_name, raw.hip), (raw.knee_name, raw.knee)):
        if x.shape != t.shape:
            raise BipedError(f"{path}: {name} has {x.size} samples for {t.size} times")
    notes = list(raw.notes)
    hip = fill_gaps(t, raw.hip, cfg.max_gap_s, raw.hip_name, path)
    knee = fill_gaps(t, raw.knee, cfg.max_gap_s, raw.knee_name, path)
    ankle = _optional_angle(t, raw.ankle, cfg.max_gap_s, raw.ankle_name, path, notes)
    heel = _optional_channel(t, raw.heel, cfg.max_gap_s, "heel marker", path, notes)
    force = _optional_channel(t, raw.force, cfg.max_gap_s, "vertical force", path, notes)
    if force is not None:
        force = orient_force(force)
    for name, x in ((raw.hip_name, hip), (raw.knee_name, knee)):
        if np.ptp(x) < np.deg2rad(1.0):
            raise BipedError(f"{path}: {name} is constant (range {np.rad2deg(np.ptp(x)):.4g} deg): not a walking recording")

    rate = cfg.resample_hz or (t.size - 1) / float(t[-1] - t[0])
    n = int(np.floor((t[-1] - t[0]) * rate + 1e-9)) + 1
    tu = t[0] + np.arange(n) / rate
    resample = lambda x: None if x is None else np.interp(tu, t, x)  # noqa: E731
    hip, knee, heel, force, ankle = (resample(x) for x in (hip, knee, heel, force, ankle))
    if n < MIN_SAMPLES:
        raise BipedError(f"{path}: only {n} samples after resampling to {rate:.4g} Hz")
    if cfg.lowpass_hz:
        hip, knee = lowpass(hip, rate, cfg.lowpass_hz), lowpass(knee, rate, cfg.lowpass_hz)
        if heel is not None:
            heel = lowpass(heel, rate, cfg.lowpass_hz)
        if ankle is not None:
            ankle = lowpass(ankle, rate, cfg.lowpass_hz)
    strikes = None
    if raw.strikes is not None:
        s = np.asarray(raw.strikes, dtype=float)
        s = s[np.isfinite(s) & (s >= tu[0]) & (s <= tu[-1])] - tu[0]
        strikes = np.sort(s) if s.size else None
    return Demonstration(t=tu - tu[0], hip=hip, knee=knee, path=str(path), sha256=file_sha256(path), format=fmt,
                         heel_forward=heel, vertical_force=force, heel_strike_times=strikes, notes=notes,
                         ankle=ankle)


def load_demonstration(path: str | Path, cfg: DemoConfig, min_period_s: float | None = None) -> Demonstration:
    """Read, check, resample, gap-fill and filter a demonstration file.

    ``min_period_s`` is the shortest gait period the period estimate considers
    (``period.min_period_s``; default its default): the sampling rate must give
    ``MIN_SAMPLES_PER_CYCLE`` samples in it.
    """
    path = table_path(Path(path))  # a walk folder: its time series
    check_input(path, "demonstration file")
    min_period_s = DEFAULT_MIN_PERIOD_S if min_period_s is None else float(min_period_s)
    fmt = detect_format(path, cfg)
    try:
        with warnings.catch_warnings(), np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
            warnings.simplefilter("error", RuntimeWarning)
            return _clean(path, fmt, READERS[fmt](path, cfg), cfg, min_period_s)
    except (FloatingPointError, RuntimeWarning) as exc:  # a safety net: the checks above should come first
        raise BipedError(f"{path}: numbers out of range in the recording ({exc})") from None
