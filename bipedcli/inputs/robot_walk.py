"""A walk of the robot as a demonstration (the paper's Section 6: "a trajectory recorded from a state-machine
controller's successful walking" instead of the human one, which did not work on the hardware).

A walk folder (``biped walk --out W``) holds ``timeseries.parquet`` (the joints' measured angles ``q_<leg>_<KIND>``,
flexion positive, one row per log step) and ``steps.parquet`` (one row per heel strike the walk's detector measured:
``time_s``, ``leg``). The demonstration is the leg ``demo.walk.leg``'s joints (hip, knee and, when the robot has one,
ankle: the kinds a human recording gives) from ``demo.walk.from_s`` on, and its heel strikes are that leg's MEASURED
strikes, used as they are (the ``events`` source of ``inputs.events``): phase 0 is never moved. ``demo.walk.angles:
commanded`` reads the angles the controller commanded (``des_<leg>_<KIND>``) instead of the measured ones.

The same two tables as CSV (``timeseries.csv``, ``steps.csv``: the same column names, ``#`` comment lines allowed)
are read the same way: the bundled recording ``demos/robot_walk/`` is that (:func:`export`, run by
``python -m bipedcli.inputs.robot_walk WALK OUT``, writes it from a walk folder; its header says the command).
"""

from __future__ import annotations

import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import check_input, shown
from bipedcli.infra.outputs import write_set
from bipedcli.settings.config import Config, load_config

TIMESERIES = "timeseries"
STEPS = "steps"
SUFFIXES = (".parquet", ".csv")
#: the joint kinds read, in the order of a human recording's (hip and knee always, the ankle when the robot has one)
KINDS = ("hip", "knee", "ankle")
#: the float format of the exported tables (rad, s)
FLOAT_FORMAT = "%.7f"


@dataclass
class WalkRecording:
    """One leg's joint angles of a walk (rad, flexion positive) and its measured heel strikes (s, same clock)."""

    t: np.ndarray
    angles: dict[str, np.ndarray]  # kind -> angle
    strikes: np.ndarray
    columns: dict[str, str]  # kind -> the column read


#: the walk's log column prefix of each kind of angle (``robot.description``'s ``q_<leg>_<KIND>``, ``des_...``)
PREFIX = {"measured": "q", "commanded": "des"}


def angle_column(leg: str, kind: str, angles: str = "measured") -> str:
    """The walk's log column of a joint's measured (or commanded) angle."""
    return f"{PREFIX[angles]}_{leg}_{kind.upper()}"


def table_path(path: Path) -> Path:
    """The walk's time-series table: ``path`` itself, or in a walk folder its timeseries.parquet (else .csv)."""
    path = Path(path)
    if path.is_dir():
        for suffix in SUFFIXES:
            if (path / (TIMESERIES + suffix)).is_file():
                return path / (TIMESERIES + suffix)
        raise BipedError(f"demonstration file {shown(path)} is not a regular file (a folder), nor a walk's output "
                         f"folder (no {TIMESERIES}.parquet or {TIMESERIES}.csv in it)")
    return path


def looks_like_walk(path: Path, head: list[str]) -> bool:
    """A parquet file, or a CSV whose first line that is no ``#`` comment has ``time_s`` and a ``q_`` column."""
    if path.suffix.lower() == ".parquet":
        return True
    first = next((line for line in head if not line.startswith("#")), "")
    names = [c.strip() for c in first.split(",")]
    return "time_s" in names and any(n.startswith("q_") for n in names)


def _read(path: Path, what: str) -> pd.DataFrame:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if path.suffix.lower() == ".parquet":
                return pd.read_parquet(path)
            return pd.read_csv(path, comment="#")
    except Exception as exc:  # pyarrow's and pandas' many error types: one line either way
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise BipedError(f"{path}: cannot read the walk's {what} ({msg})") from None


def steps_path(table: Path) -> Path:
    """The heel-strike table beside a time-series table: steps.parquet beside timeseries.parquet (.csv: .csv)."""
    return table.with_name(STEPS + table.suffix.lower())


def _numeric(df: pd.DataFrame, names: list[str], path: Path) -> dict[str, np.ndarray]:
    out = {}
    for n in names:
        x = pd.to_numeric(df[n], errors="coerce").to_numpy(dtype=float)
        if not np.all(np.isfinite(x)):
            raise BipedError(f"{path}: column '{n}' has a missing or non-numeric value at data row "
                             f"{int(np.argmax(~np.isfinite(x))) + 1}")
        out[n] = x
    return out


def read_walk(path: Path, leg: str, from_s: float, angles: str = "measured") -> WalkRecording:
    """The joints of ``leg`` (their ``angles``: measured or commanded) and its measured heel strikes from ``from_s``
    on (times as the walk's clock)."""
    path = check_input(table_path(path), "walk time series")
    steps_file = steps_path(path)
    if not steps_file.is_file():
        raise BipedError(f"{path}: no {steps_file.name} beside it: the walk's measured heel strikes are phase 0 "
                         f"(a walk folder holds both)")
    ts, steps = _read(path, "time series"), _read(check_input(steps_file, "walk heel strikes"), "heel strikes")
    kinds = [k for k in KINDS if angle_column(leg, k, angles) in ts.columns]
    need = ["time_s"] + [angle_column(leg, k, angles) for k in KINDS[:2]]
    missing = [c for c in need if c not in ts.columns]
    if missing:
        pre = PREFIX[angles] + "_"
        legs = sorted({c.split("_")[1] for c in ts.columns if c.startswith(pre) and c.count("_") >= 2})
        raise BipedError(f"{path}: no column '{missing[0]}' (demo.walk.leg = {leg}, demo.walk.angles = {angles}; "
                         f"the legs with such columns: {', '.join(legs) or 'none'})")
    for c in ("time_s", "leg"):
        if c not in steps.columns:
            raise BipedError(f"{steps_file}: no column '{c}' (not a walk's heel-strike table)")
    cols = {k: angle_column(leg, k, angles) for k in kinds}
    values = _numeric(ts, ["time_s"] + list(cols.values()), path)
    t = values["time_s"]
    keep = t >= from_s - 1e-9
    if keep.sum() < 2:
        raise BipedError(f"{path}: the walk ends at {t[-1] if t.size else 0:.4g} s, before demo.walk.from_s = "
                         f"{from_s:g} s")
    leg_steps = steps[steps["leg"].astype(str) == leg]
    strikes = _numeric(leg_steps, ["time_s"], steps_file)["time_s"] if len(leg_steps) else np.array([])
    strikes = np.sort(strikes[(strikes >= t[keep][0]) & (strikes <= t[keep][-1])])
    if not strikes.size:
        raise BipedError(f"{steps_file}: no heel strike of leg {leg} after demo.walk.from_s = {from_s:g} s "
                         "(did the walk fall?)")
    return WalkRecording(t=t[keep], angles={k: values[c][keep] for k, c in cols.items()}, strikes=strikes,
                         columns=cols)


# --------------------------------------------------------------------------- the bundled recording
def _flat(tree: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in tree.items():
        out.update(_flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
    return out


def walk_command(walk: Path, base: str | None = None) -> str:
    """The ``biped walk`` command that made the walk folder ``walk``: its config.yaml's keys that differ from the
    defaults (or from the config ``base``, then ``--config BASE``), as ``--set KEY=VALUE`` (the config written
    beside every walk is the one it ran)."""
    try:
        ran = _flat(yaml.safe_load((Path(walk) / "config.yaml").read_text(encoding="utf-8")))
    except (OSError, ValueError, AttributeError, yaml.YAMLError) as exc:
        raise BipedError(f"{walk}: no readable config.yaml of the walk ({type(exc).__name__})") from None
    default = _flat((load_config(base) if base else Config()).model_dump(mode="json"))
    sets = [f"--set {k}={yaml.safe_dump(v, default_flow_style=True).strip().removesuffix('...').strip()}"
            for k, v in ran.items() if default.get(k, object()) != v]
    return " ".join(["biped walk", *([f"--config {base}"] if base else []), *sets, "--out W"])


def export(walk: Path, leg: str, from_s: float, out_name: str, base: str | None = None) -> dict[str, str]:
    """The CSV tables (name -> text) of the walk folder ``walk``'s ``leg`` from ``from_s`` on, as
    :func:`read_walk` reads them: timeseries.csv (time_s and the leg's measured angles) and steps.csv (every heel
    strike from ``from_s``: time_s, leg); each starts with ``#`` lines naming the commands that made them."""
    table = check_input(table_path(walk), "walk time series")
    ts, steps = _read(table, "time series"), _read(check_input(steps_path(table), "walk heel strikes"), "heel strikes")
    rec = read_walk(walk, leg, from_s)
    head = (f"# The robot's own walk: leg {leg}'s measured joint angles (rad, flexion positive) and the walk's "
            f"measured heel strikes,\n# from {from_s:g} s on (bipedcli.inputs.robot_walk). Made by:\n"
            f"#   {walk_command(walk, base)}\n#   python -m bipedcli.inputs.robot_walk W {out_name} {leg} {from_s:g}"
            f"{' ' + base if base else ''}\n")
    cols = ["time_s"] + [angle_column(leg, k) for k in KINDS if angle_column(leg, k) in ts.columns]
    ts = ts.loc[ts["time_s"] >= rec.t[0], cols]
    steps = steps.loc[steps["time_s"] >= rec.t[0], ["time_s", "leg"]]
    return {"timeseries.csv": head + ts.to_csv(index=False, float_format=FLOAT_FORMAT, lineterminator="\n"),
            "steps.csv": head + steps.to_csv(index=False, float_format=FLOAT_FORMAT, lineterminator="\n")}


def main(argv: list[str]) -> int:
    """``python -m bipedcli.inputs.robot_walk WALK OUT [LEG FROM_S [BASE]]``: OUT/timeseries.csv and steps.csv from
    the walk folder WALK (default leg R from 30 s; BASE: the config the header's walk command starts from); bad
    input: one line on stderr, exit 2."""
    if len(argv) not in (2, 4, 5):
        print("usage: python -m bipedcli.inputs.robot_walk WALK_FOLDER OUT_FOLDER [LEG FROM_S [BASE_CONFIG]]",
              file=sys.stderr)
        return 2
    walk, out = Path(argv[0]), Path(argv[1])
    try:
        leg, from_s = (argv[2], float(argv[3])) if len(argv) >= 4 else ("R", 30.0)
        base = argv[4] if len(argv) == 5 else None
        write_set(out, export(walk, leg, from_s, out.as_posix(), base))  # staged, swapped in; nothing else in OUT
    except (BipedError, OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
