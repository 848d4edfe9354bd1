"""Reading a human walking demonstration (right hip and knee, sagittal plane).

Three formats are read as they come from the lab, the user converts nothing:

- ``csv``: the canonical table ``time_s, hip_flexion_deg, knee_flexion_deg``;
- ``mot``: OpenSim motion files (``hip_flexion_r``, ``knee_angle_r`` with flexion
  negative), header ending in ``endheader``;
- ``markers``: sagittal marker tables like Moore et al. (2015): segment angle
  phi = atan2(dx, -dy) of each proximal-to-distal vector; hip = phi(thigh) -
  phi(trunk), knee = phi(thigh) - phi(shank).

Then the samples are put on a uniform grid, short NaN gaps are interpolated (long
ones refused) and an optional zero-phase low-pass filter is applied. Angles are in
radians, flexion positive.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.signal import butter, sosfiltfilt

from .config import AngleColumns, DemoConfig, MarkerColumns
from .errors import BipedError

MIN_SAMPLES = 20


@dataclass
class Demonstration:
    """A demonstration on a uniform time grid (angles in rad, flexion positive)."""

    t: np.ndarray
    hip: np.ndarray
    knee: np.ndarray
    path: str = ""
    sha256: str = ""
    format: str = ""
    #: optional event channels: heel forward of the hip (m), vertical force under the foot (N)
    heel_forward: np.ndarray | None = None
    vertical_force: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def rate_hz(self) -> float:
        return 1.0 / float(self.t[1] - self.t[0])

    @property
    def duration_s(self) -> float:
        return float(self.t[-1] - self.t[0])


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


# --------------------------------------------------------------------------- format sniffing
def _head(path: Path, n: int = 60) -> list[str]:
    try:
        with open(path, encoding="utf-8", errors="strict") as fh:
            return [line for _, line in zip(range(n), fh)]
    except UnicodeDecodeError:
        raise BipedError(f"{path}: not a text file (unknown demonstration format)") from None


def detect_format(path: Path, cfg: DemoConfig) -> str:
    """Pick csv | mot | markers from the extension and the header."""
    if cfg.format != "auto":
        return cfg.format
    head = _head(path)
    if not head:
        raise BipedError(f"{path}: file is empty")
    suffix = path.suffix.lower()
    if suffix in (".mot", ".sto") or any(line.strip().lower() == "endheader" for line in head):
        return "mot"
    first = head[0].lstrip("%").replace(",", " ").split()
    if cfg.markers.time_column in first and cfg.markers.trunk + cfg.markers.x_suffix in first:
        return "markers"
    if cfg.csv.time_column in first or suffix == ".csv":
        return "csv"
    raise BipedError(
        f"{path}: unknown demonstration format (expected a CSV with '{cfg.csv.time_column}', "
        f"an OpenSim .mot, or a marker table with '{cfg.markers.time_column}'); set demo.format")


# --------------------------------------------------------------------------- readers
def _require(columns, names: list[str], path: Path, what: str) -> None:
    missing = [n for n in names if n not in columns]
    if missing:
        have = ", ".join(list(columns)[:8]) + (", ..." if len(columns) > 8 else "")
        raise BipedError(f"{path}: missing {what} column '{missing[0]}' (found: {have})")


def _numeric(df: pd.DataFrame, path: Path) -> pd.DataFrame:
    try:
        return df.apply(pd.to_numeric, errors="raise").astype(float)
    except (ValueError, TypeError) as exc:
        raise BipedError(f"{path}: non-numeric value in the table ({str(exc).splitlines()[0]})") from None


def _angle_table(df: pd.DataFrame, cols: AngleColumns, path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    df.columns = [str(c).strip() for c in df.columns]
    _require(df.columns, [cols.time_column, cols.hip_column, cols.knee_column], path, "angle")
    df = _numeric(df[[cols.time_column, cols.hip_column, cols.knee_column]], path)
    t = df[cols.time_column].to_numpy()
    hip = cols.hip_sign * df[cols.hip_column].to_numpy()
    knee = cols.knee_sign * df[cols.knee_column].to_numpy()
    if cols.units == "deg":
        for name, x in ((cols.hip_column, hip), (cols.knee_column, knee)):
            finite = x[np.isfinite(x)]
            if finite.size and np.ptp(finite) < 2 * np.pi and np.max(np.abs(finite)) <= np.pi:
                raise BipedError(
                    f"{path}: column '{name}' spans only {np.ptp(finite):.2f} units: it looks like radians, "
                    f"not degrees (set demo units: rad if so)")
            if finite.size and np.max(np.abs(finite)) > 360:
                raise BipedError(f"{path}: column '{name}' reaches {np.max(np.abs(finite)):.0f}: not a joint angle in degrees")
        hip, knee = np.deg2rad(hip), np.deg2rad(knee)
    return t, hip, knee


def read_csv(path: Path, cfg: DemoConfig):
    try:
        df = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise BipedError(f"{path}: cannot parse as CSV ({str(exc).splitlines()[0]})") from None
    return (*_angle_table(df, cfg.csv, path), None, None)


def read_mot(path: Path, cfg: DemoConfig):
    lines = _head(path, 200)
    end = next((i for i, line in enumerate(lines) if line.strip().lower() == "endheader"), None)
    if end is None:
        raise BipedError(f"{path}: OpenSim file without an 'endheader' line")
    cols = cfg.mot
    for line in lines[:end]:
        if line.strip().lower().startswith("indegrees="):
            in_deg = line.strip().split("=", 1)[1].strip().lower() == "yes"
            if in_deg != (cols.units == "deg"):
                cols = cols.model_copy(update={"units": "deg" if in_deg else "rad"})
    try:
        df = pd.read_csv(path, sep="\t", skiprows=end + 1, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise BipedError(f"{path}: cannot parse the OpenSim table ({str(exc).splitlines()[0]})") from None
    return (*_angle_table(df, cols, path), None, None)


def _segment_angle(prox: tuple[np.ndarray, np.ndarray], dist: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """phi = atan2(dx, -dy) of the proximal-to-distal vector (0 = hanging straight down)."""
    return np.arctan2(dist[0] - prox[0], -(dist[1] - prox[1]))


def read_markers(path: Path, cfg: DemoConfig):
    m: MarkerColumns = cfg.markers
    header = _head(path, 1)[0].lstrip("%").replace(",", " ").split()
    try:
        df = pd.read_csv(path, sep=r"[\s,]+", skiprows=1, header=None, engine="python", na_values=["NaN", "nan"])
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise BipedError(f"{path}: cannot parse the marker table ({str(exc).splitlines()[0]})") from None
    df = df.dropna(axis=1, how="all")
    if df.shape[1] != len(header):
        raise BipedError(f"{path}: header names {len(header)} columns but rows have {df.shape[1]}")
    df.columns = header
    names = [m.time_column] + [mk + s for mk in (m.trunk, m.hip, m.knee, m.ankle) for s in (m.x_suffix, m.y_suffix)]
    _require(df.columns, names, path, "marker")
    df = _numeric(df, path)

    def xy(marker: str) -> tuple[np.ndarray, np.ndarray]:
        return df[marker + m.x_suffix].to_numpy(), df[marker + m.y_suffix].to_numpy()

    trunk = _segment_angle(xy(m.hip), xy(m.trunk)) + np.pi  # hip -> shoulder points up: flip
    trunk = np.angle(np.exp(1j * trunk))
    thigh = _segment_angle(xy(m.hip), xy(m.knee))
    shank = _segment_angle(xy(m.knee), xy(m.ankle))
    hip = np.angle(np.exp(1j * (thigh - trunk)))
    knee = np.angle(np.exp(1j * (thigh - shank)))
    heel = None
    if m.heel and m.heel + m.x_suffix in df.columns:
        heel = df[m.heel + m.x_suffix].to_numpy() - df[m.hip + m.x_suffix].to_numpy()
    force = df[m.vertical_force].to_numpy() if m.vertical_force and m.vertical_force in df.columns else None
    return df[m.time_column].to_numpy(), hip, knee, heel, force


READERS = {"csv": read_csv, "mot": read_mot, "markers": read_markers}


# --------------------------------------------------------------------------- cleaning
def _check_time(t: np.ndarray, path: Path) -> None:
    if t.size < MIN_SAMPLES:
        raise BipedError(f"{path}: only {t.size} samples; a demonstration needs at least {MIN_SAMPLES}")
    if not np.all(np.isfinite(t)):
        raise BipedError(f"{path}: the time column has missing values")
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if bad.size:
        i = int(bad[0]) + 1
        raise BipedError(f"{path}: time is not strictly increasing at row {i + 1} (t = {t[i]:g} s after {t[i - 1]:g} s)")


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
            where = "at the start" if s == 0 else "at the end" if e == t.size else f"at t = {t[s]:.3f} s"
            raise BipedError(
                f"{path}: {name} has a gap of {e - s} missing samples ({t1 - t0:.3f} s) {where}, "
                f"too long to fill (demo.max_gap_s = {max_gap_s:g})")
    good = ~bad
    return np.interp(t, t[good], x[good])


def lowpass(x: np.ndarray, rate_hz: float, cutoff_hz: float) -> np.ndarray:
    """4th-order zero-phase Butterworth low-pass."""
    if cutoff_hz >= 0.5 * rate_hz:
        return x
    sos = butter(4, cutoff_hz, fs=rate_hz, output="sos")
    return sosfiltfilt(sos, x)


def load_demonstration(path: str | Path, cfg: DemoConfig) -> Demonstration:
    """Read, check, resample, gap-fill and filter a demonstration file."""
    path = Path(path)
    if not path.is_file():
        raise BipedError(f"demonstration file not found: {path}")
    fmt = detect_format(path, cfg)
    t, hip, knee, heel, force = READERS[fmt](path, cfg)
    _check_time(t, path)
    names = {"csv": cfg.csv, "mot": cfg.mot}.get(fmt)
    hip_name = names.hip_column if names else "hip angle"
    knee_name = names.knee_column if names else "knee angle"
    hip = fill_gaps(t, hip, cfg.max_gap_s, hip_name, path)
    knee = fill_gaps(t, knee, cfg.max_gap_s, knee_name, path)
    if heel is not None:
        heel = fill_gaps(t, heel, cfg.max_gap_s, "heel marker", path) if np.isfinite(heel).sum() > 0.9 * heel.size else None
    if force is not None:
        force = fill_gaps(t, force, cfg.max_gap_s, "vertical force", path) if np.isfinite(force).sum() > 0.9 * force.size else None
    for name, x in ((hip_name, hip), (knee_name, knee)):
        if np.ptp(x) < np.deg2rad(1.0):
            raise BipedError(f"{path}: {name} is constant (range {np.rad2deg(np.ptp(x)):.2g} deg): not a walking recording")

    rate = cfg.resample_hz or (t.size - 1) / float(t[-1] - t[0])
    n = int(np.floor((t[-1] - t[0]) * rate + 1e-9)) + 1
    tu = t[0] + np.arange(n) / rate
    resample = lambda x: None if x is None else np.interp(tu, t, x)  # noqa: E731
    hip, knee, heel, force = (resample(x) for x in (hip, knee, heel, force))
    if n < MIN_SAMPLES:
        raise BipedError(f"{path}: only {n} samples after resampling to {rate:g} Hz")
    if cfg.lowpass_hz:
        hip, knee = lowpass(hip, rate, cfg.lowpass_hz), lowpass(knee, rate, cfg.lowpass_hz)
        if heel is not None:
            heel = lowpass(heel, rate, cfg.lowpass_hz)
    return Demonstration(t=tu - tu[0], hip=hip, knee=knee, path=str(path), sha256=file_sha256(path), format=fmt,
                         heel_forward=heel, vertical_force=force)
