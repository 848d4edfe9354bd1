"""`biped walk`: run the closed loop, then build its tables, summary, rerun stream and figures."""

from __future__ import annotations

import io
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from bipedcli.core.weights import WeightFile
from bipedcli.graphics.filmstrip import filmstrip_png, frame_times
from bipedcli.graphics.plots import walk_figure
from bipedcli.graphics.recording import write_rrd
from bipedcli.robot.description import (
    RobotDescription,
    default_description,
    joint_labels,
)
from bipedcli.robot.model import skeleton
from bipedcli.robot.terrain import Terrain
from bipedcli.settings.config import Config
from bipedcli.experiments.walk_summary import LAST_STEPS, WalkSummary
from bipedcli.sim.loop import WalkSimulation, walk_duration
from bipedcli.sim.crossing import Crossing
from bipedcli.sim.task import Walk, run_task

SIDES = {"L": "left", "R": "right"}


def timeseries_fields(desc: RobotDescription) -> dict[str, tuple[str, str]]:
    """column -> (unit, description): the field metadata of timeseries.parquet (one row every sim.log_every
    steps), for the robot ``desc`` (its joints' labels, its legs)."""
    J, legs = desc.labels, [SIDES.get(leg.name, leg.name) for leg in desc.legs]
    names = [leg.name for leg in desc.legs]
    return {
        "time_s": ("s", "simulated time"),
        "cpg_on": ("bool", "the CPG drives the joints (false during the scripted first step)"),
        "phi_ref": ("rad", "reference oscillator phase, unwrapped (NaN before the CPG starts)"),
        "omega_ref": ("rad/s", "reference oscillator frequency omega (adapted at each heel strike)"),
        **{f"phi_{j}": ("rad", f"{j} oscillator phase, unwrapped (NaN before the CPG starts)") for j in J},
        **{f"des_{j}": ("rad", f"{j} desired angle: the DMP output (before the CPG starts: the first-step script)")
           for j in J},
        **{f"q_{j}": ("rad", f"{j} measured angle (flexion positive)") for j in J},
        **{f"tau_{j}": ("N m", f"{j} PD servo torque kp (y - q) + kd (dy/dt - dq/dt), clipped to the motor limit")
           for j in J},
        **{f"touch_{n}": ("N", f"{side} foot touch sensor: normal contact force") for n, side in zip(names, legs)},
        **{f"contact_{n}": ("bool", f"heel-strike detector: {side} foot in contact (hysteresis on touch_{n})")
           for n, side in zip(names, legs)},
        "torso_x": ("m", "torso (hip joint) x along the boom, from the start position"),
        "torso_z": ("m", "torso (hip joint) height above the floor"),
        "torso_pitch": ("rad", "torso pitch, positive = leaning forward"),
        "push_n": ("N", "horizontal force applied to the torso, positive = forward (the push test)"),
    }


def __getattr__(name: str):
    """``TIMESERIES_FIELDS``: the bundled robot's ``timeseries_fields``."""
    if name == "TIMESERIES_FIELDS":
        return timeseries_fields(default_description())
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# the same for steps.parquet (one row per heel strike)
STEPS_FIELDS: dict[str, tuple[str, str]] = {
    "step": ("1", "heel strike index; 0 is the strike that starts the CPG"),
    "time_s": ("s", "simulated time of the heel strike"),
    "leg": ("-", "the leg that struck: L or R"),
    "step_period_s": ("s", "time since the other leg's previous heel strike (NaN for the first)"),
    "omega_after_rad_s": ("rad/s", "reference frequency omega after this strike's adaptation"),
    "phi_ref_before_rad": ("rad", "reference phase, unwrapped, just before this strike's phase reset "
                                  "(NaN for the first)"),
    "foot_x_m": ("m", "x of the striking foot's centre"),
}


@dataclass
class WalkResult:
    sim: WalkSimulation
    timeseries: pd.DataFrame
    steps: pd.DataFrame
    summary: dict  # summary.json's (``record.to_dict()``)
    record: WalkSummary | None = None


def run_walk(cfg: Config, weights: WeightFile, duration: float | None = None, progress=None) -> WalkResult:
    duration = walk_duration(cfg) if duration is None else duration
    sim = WalkSimulation(cfg, weights)
    t0 = time.perf_counter()
    episode = Crossing if Terrain.of(cfg.terrain).feature is not None else Walk  # a terrain's feature: over it
    run_task(sim, episode(duration, log_every=cfg.sim.log_every, progress=progress))
    return walk_result(cfg, sim, time.perf_counter() - t0)


def walk_result(cfg: Config, sim: WalkSimulation, wall: float) -> WalkResult:
    """The tables and summary of a finished (or stopped) walk; ``wall``: wall-clock seconds it took.

    Shared by ``run_walk`` and ``viewer.view_walk`` (the same walk watched in real time).
    """
    ts = pd.DataFrame(sim.log_array(), columns=sim.columns)
    for col in ["cpg_on"] + [f"contact_{leg.name}" for leg in sim.desc.legs]:
        ts[col] = ts[col].astype(bool)
    steps = pd.DataFrame({
        "step": np.arange(len(sim.strikes)),
        "time_s": [s.time_s for s in sim.strikes],
        "leg": pd.array([s.leg for s in sim.strikes], dtype="str"),
        "step_period_s": [np.nan if s.step_period_s is None else s.step_period_s for s in sim.strikes],
        "omega_after_rad_s": [s.omega_after for s in sim.strikes],
        "phi_ref_before_rad": [s.phi_ref_before for s in sim.strikes],
        "foot_x_m": [s.x_m for s in sim.strikes],
    })
    record = WalkSummary.of(cfg, sim, wall)
    return WalkResult(sim, ts, steps, record.to_dict(), record)


def parquet_with_units(df: pd.DataFrame, fields: dict[str, tuple[str, str]]) -> bytes:
    """``df`` as parquet, each column's unit and description in its field metadata.

    Units: SI, products with a space ("N m"), "1" = a dimensionless count, "bool" = a flag,
    "-" = a label. timeseries.parquet (``timeseries_fields``; <J> = a joint's label, its leg and kind, e.g.
    ``L`` and ``HIP``; touch and contact columns per leg):

    ==================  =====  ====================================================================
    column              unit   description
    ==================  =====  ====================================================================
    time_s              s      simulated time
    cpg_on              bool   the CPG drives the joints (false during the scripted first step)
    phi_ref             rad    reference oscillator phase, unwrapped (NaN before the CPG starts)
    omega_ref           rad/s  reference oscillator frequency omega (adapted at each heel strike)
    phi_<J>             rad    oscillator phase of joint <J>, unwrapped (NaN before the CPG starts)
    des_<J>             rad    desired angle: the DMP output (before the CPG: the first-step script)
    q_<J>               rad    measured joint angle (flexion positive)
    tau_<J>             N m    PD servo torque at the joint, clipped to the motor limit
    touch_L, touch_R    N      foot touch sensor: normal contact force
    contact_L, _R       bool   heel-strike detector's contact state (hysteresis on touch_*)
    torso_x             m      torso (hip joint) x along the boom, from the start position
    torso_z             m      torso (hip joint) height above the floor
    torso_pitch         rad    torso pitch, positive = leaning forward
    push_n              N      horizontal force on the torso, positive = forward (push test)
    ==================  =====  ====================================================================

    steps.parquet (``STEPS_FIELDS``, one row per heel strike):

    ==================  =====  ====================================================================
    step                1      heel strike index; 0 is the strike that starts the CPG
    time_s              s      simulated time of the heel strike
    leg                 -      the leg that struck: L or R
    step_period_s       s      time since the other leg's previous heel strike (NaN for the first)
    omega_after_rad_s   rad/s  reference frequency omega after this strike's adaptation
    phi_ref_before_rad  rad    reference phase just before this strike's phase reset (NaN first)
    foot_x_m            m      x of the striking foot's centre
    ==================  =====  ====================================================================

    Read them back with ``read_units`` (or ``pyarrow.parquet.read_schema(path).field(col).metadata``).
    """
    table = pa.Table.from_pandas(df, preserve_index=False)
    missing = [c for c in table.column_names if c not in fields]
    if missing:
        raise ValueError(f"no unit for column(s) {missing}")
    schema = pa.schema([f.with_metadata({b"unit": fields[f.name][0].encode(),
                                         b"description": fields[f.name][1].encode()}) for f in table.schema],
                       metadata=table.schema.metadata)
    buf = io.BytesIO()
    pq.write_table(pa.Table.from_arrays(table.columns, schema=schema), buf)
    return buf.getvalue()


def read_units(path) -> dict[str, str]:
    """The unit of every column of a parquet file written by ``parquet_with_units`` ("" where none is stored)."""
    return {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in pq.read_schema(path)}


def qpos_rows(ts: pd.DataFrame, z0: float) -> np.ndarray:
    """Recorded generalized positions (n, 3 + joints) from the timeseries: the description's ``qpos_names``
    (the boom's x, z, pitch, then the joints in the table's order, which is the description's)."""
    return np.column_stack([ts["torso_x"], ts["torso_z"] - z0, ts["torso_pitch"],
                            *[ts[f"q_{j}"] for j in joint_labels(ts.columns)]])


STOP_FILM_S = 2.0  # a stopped walk's filmstrip: this long from the stop's heel strike (at 5 fps)


def filmstrip_window(steps: pd.DataFrame, ts: pd.DataFrame, summary: dict | None = None) -> tuple[float, float, float]:
    """(start, end, fps): the stop (from its heel strike, 5 fps) for a walk that stopped, else the last complete
    step (between the last two heel strikes) at 15 fps, else the last 0.4 s."""
    s = summary or {}
    if s.get("stopped") and s.get("stop_strike_s") is not None:
        a = float(s["stop_strike_s"])
        return a, min(a + STOP_FILM_S, float(ts["time_s"].iloc[-1])), 5.0
    t = steps["time_s"].to_numpy()
    if t.size >= 3:
        return float(t[-2]), float(t[-1]), 15.0
    end = float(ts["time_s"].iloc[-1])
    return max(0.0, end - 0.4), end, 15.0


def artefacts(result: WalkResult, figure: bool = True) -> dict[str, bytes]:
    """timeseries.parquet, steps.parquet (with units, see ``parquet_with_units``), walk.rrd, filmstrip.png and
    (``figure``) walk.png, as bytes (written atomically by the caller)."""

    sim, ts, steps = result.sim, result.timeseries, result.steps
    q = qpos_rows(ts, sim.z0)
    points = skeleton(sim.m, q)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "walk.rrd"
        write_rrd(path, ts, points, steps, model=sim.m)
        rrd = path.read_bytes()
    a, b, fps = filmstrip_window(steps, ts, result.summary)
    times = frame_times(a, b, fps)
    idx = np.clip(np.searchsorted(ts["time_s"].to_numpy(), times), 0, len(ts) - 1)
    what = "the stop" if fps != 15.0 else "one step"
    png, how = filmstrip_png(sim.m, ts["time_s"].to_numpy()[idx], q[idx], points[idx],
                             f"{what} at {fps:g} fps ({a:.2f}-{b:.2f} s)")
    result.summary["filmstrip_renderer"] = how
    files = {"timeseries.parquet": parquet_with_units(ts, timeseries_fields(sim.desc)),
             "steps.parquet": parquet_with_units(steps, STEPS_FIELDS), "walk.rrd": rrd, "filmstrip.png": png}
    if figure:
        files["walk.png"] = walk_figure(ts, steps)
    return files


#: omega still moving by more than this over the last LAST_STEPS steps: the walk has not converged
CONVERGED_OMEGA_CHANGE = 0.005


def walk_warnings(s: dict) -> list[str]:
    """What a walk's summary says may be wrong: a gait still converging (by how much, and how long to run)."""
    out = list(s.get("joint_limit_warnings") or [])
    d = s.get("omega_change_last_steps")
    if not s.get("fell") and d is None and (s.get("n_steps") or 0) >= 2:
        out.append(f"{s.get('n_steps')} steps are too few to tell whether the gait has converged (omega's change "
                   f"is judged over the last {LAST_STEPS}): run longer, e.g. --duration 60")
    if not s.get("fell") and d is not None and abs(d) > CONVERGED_OMEGA_CHANGE:
        longer = max(2 * float(s.get("sim_time_s") or 0), 60.0)
        out.append(f"the gait is still converging: omega changed {100 * d:+.1f}% over the last {LAST_STEPS} steps "
                   f"(converged: below {100 * CONVERGED_OMEGA_CHANGE:g}%); its period and omega are not final: "
                   f"run longer, e.g. --duration {longer:g}")
    if s.get("crossed_feature") is False and not s.get("fell"):
        out.append(f"the walk did not get over the {s.get('terrain_kind')} before it ended (torso "
                   f"{s.get('torso_x_past_feature_m', 0):+.2f} m past its end): run longer")
    return out


def terrain_line(s: dict) -> str | None:
    """The terrain's outcome in a line (None on flat ground): over the feature or not, steps on it."""
    if s.get("crossed_feature") is None:
        return None
    how = "over it" if s["crossed_feature"] else ("fell" if s.get("fell") else "not over it when the walk ended")
    return (f"{s.get('terrain_kind')} from x = {s.get('feature_start_x_m'):.2f} to {s.get('feature_end_x_m'):.2f} m: "
            f"{how}; {s.get('steps_on_feature')} heel strikes on it")
