"""The walk as a rerun stream (``walk.rrd``): the robot drawn over time, joint signals, phases, omega,
heel strikes. Everything is buffered in numpy and sent in bulk with ``send_columns``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import rerun as rr

JOINTS = ("L_HIP", "L_KNEE", "R_HIP", "R_KNEE")


def write_rrd(path: Path, ts: pd.DataFrame, points: np.ndarray, steps: pd.DataFrame, app_id: str = "bipedcli_walk") -> None:
    rec = rr.RecordingStream(app_id)
    rec.save(str(path))
    t = ts["time_s"].to_numpy()
    idx = [rr.TimeColumn("time", duration=t)]
    n = t.size
    # the robot: torso, left leg, right leg as line strips, joints as points (planar, y = 0 drawn at the leg's side)
    strips = []
    for p in points:
        strips += [p[[0, 1]], p[[1, 2, 3]] + [0, 0.04, 0], p[[1, 4, 5]] + [0, -0.04, 0]]
    colors = np.tile(np.array([[190, 100, 60, 255], [50, 130, 220, 255], [220, 90, 90, 255]], np.uint8), (n, 1))
    rec.send_columns("robot/links", indexes=idx,
                     columns=rr.LineStrips3D.columns(strips=strips, colors=colors).partition([3] * n))
    rec.send_columns("robot/joints", indexes=idx,
                     columns=rr.Points3D.columns(positions=points.reshape(-1, 3)).partition([points.shape[1]] * n))
    rec.log("world/floor", rr.LineStrips3D([[[float(points[:, :, 0].min()) - 0.5, 0, 0],
                                             [float(points[:, :, 0].max()) + 0.5, 0, 0]]]), static=True)
    for j in JOINTS:
        for kind, col in (("desired", f"des_{j}"), ("actual", f"q_{j}"), ("torque", f"tau_{j}"), ("phase", f"phi_{j}")):
            ent = f"signals/{j}/{kind}"
            vals = ts[col].to_numpy()
            if kind == "phase":
                vals = np.mod(vals, 2 * np.pi)
            rec.log(ent, rr.SeriesLines(names=f"{j} {kind}"), static=True)
            rec.send_columns(ent, indexes=idx, columns=rr.Scalars.columns(scalars=vals))
    for ent, col in (("cpg/omega_ref", "omega_ref"), ("cpg/phi_ref", "phi_ref"), ("contact/touch_L", "touch_L"),
                     ("contact/touch_R", "touch_R"), ("torso/x", "torso_x"), ("torso/z", "torso_z"),
                     ("torso/pitch", "torso_pitch"), ("push/force", "push_n")):
        vals = ts[col].to_numpy()
        if col == "phi_ref":
            vals = np.mod(vals, 2 * np.pi)
        rec.send_columns(ent, indexes=idx, columns=rr.Scalars.columns(scalars=vals))
    if len(steps):
        st = steps["time_s"].to_numpy()
        legs = steps["leg"].tolist()
        rec.send_columns("events/heel_strike", indexes=[rr.TimeColumn("time", duration=st)],
                         columns=rr.TextLog.columns(text=[f"{leg} heel strike" for leg in legs]))
        rec.send_columns("events/step_period", indexes=[rr.TimeColumn("time", duration=st)],
                         columns=rr.Scalars.columns(scalars=steps["step_period_s"].to_numpy(dtype=float, na_value=np.nan)))
    rec.flush()
