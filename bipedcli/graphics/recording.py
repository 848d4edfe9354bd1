"""The walk as a rerun stream (``walk.rrd``, open with ``rerun walk.rrd``).

The file carries its own blueprint (layout): the robot in 3D beside time series of
desired vs actual joint angles (one view per joint, as in the paper's Fig. 2-3), the
joint torques, the CPG's frequency and phase, the foot contact forces and the torso.

Entities (time line ``time``, simulated seconds; the unit of every signal is the
last-but-one or last segment of its path and in its series name, and is also logged
as static ``unit`` / ``description`` values on the entity):

=====================================  ============================================
``world/floor``                        static checker tiles (Boxes3D), m, at the floor's height
``world/terrain``                      static terrain (Boxes3D: slope, step, rough, the
                                       seesaw's pivot and plate at rest), m
``robot``                              Transform3D: (torso_x, 0, 0) per time step, m
``robot/links``                        Capsules3D, one per link per time step (torso, then
                                       each leg's bodies: the 5-link's thigh and shank,
                                       a 7-link's foot too; then each sole, from the
                                       foot geom's heel to its toe: robot.model.soles),
                                       in the robot frame: translations, quaternions,
                                       lengths and radii, m
``robot/joints``                       Points3D per time step (torso top, hip, each
                                       leg's joints below the hip and its foot; each
                                       sole's heel and toe)
``signals/<J>/angle_rad/desired``      desired joint angle (DMP output), rad
``signals/<J>/angle_rad/actual``       measured joint angle, rad
``signals/<J>/torque_Nm``              PD torque at the joint, N m
``signals/<J>/phase_rad``              oscillator phase mod 2 pi, rad
``cpg/omega_ref_rad_s``                reference frequency omega, rad/s
``cpg/phi_ref_rad``                    reference phase mod 2 pi, rad
``contact/touch_L_N``, ``touch_R_N``   foot touch force, N
``torso/x_m``, ``torso/z_m``           boom slide position and hip height, m
``torso/pitch_rad``                    torso pitch (+ = leaning forward), rad
``push/force_N``                       horizontal push on the torso, N
``events/heel_strike``                 TextLog, one per heel strike
``events/step_period_s``               step period at each heel strike, s
=====================================  ============================================

<J> is a joint's label (its leg and kind, e.g. L and HIP: robot.description). Everything per time step is buffered in numpy
and sent in bulk with ``send_columns`` (a 60 s walk logged at 200 Hz writes in a
fraction of a second).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np
import pandas as pd

from bipedcli.robot.description import joint_labels
from bipedcli.robot.model import skeleton_links

if TYPE_CHECKING:
    import rerun.blueprint as rrb

TIMELINE = "time"

# the 5-link biped's links without a model (name, geom, index of the start and end point in robot.skeleton's
# rows); with a model: robot.model.skeleton_links
LINKS = (("torso", -1, 1, 0), ("thigh_l", -1, 1, 2), ("shank_l", -1, 2, 3), ("thigh_r", -1, 1, 4),
         ("shank_r", -1, 4, 5))
DEFAULT_RADII = (0.03, 0.015, 0.01, 0.015, 0.01)
DEFAULT_COLORS = ((191, 102, 64), (51, 128, 217), (51, 128, 217), (217, 89, 89), (217, 89, 89))
JOINT_POINT_RADII = np.array([0.012, 0.02, 0.014, 0.02, 0.014, 0.02], np.float32)
JOINT_POINT_COLORS = np.array([[120, 60, 40], [60, 60, 60], [30, 80, 150], [40, 40, 40], [150, 50, 50],
                               [40, 40, 40]], np.uint8)
#: per leg (left, right): the colour of its first joint's signals, then of the joints below it
LEG_SHADES = (((51, 128, 217), (31, 90, 160)), ((217, 89, 89), (160, 50, 50)))


def _legs(labels) -> dict[str, list[str]]:
    """leg -> its joints' labels, in order."""
    out: dict[str, list[str]] = {}
    for lab in labels:
        out.setdefault(lab.split("_", 1)[0], []).append(lab)
    return out


def joint_colors(labels) -> dict[str, tuple[int, int, int]]:
    """The colour of each joint's signals: its leg's shade, darker below the first joint."""
    out = {}
    for i, joints in enumerate(_legs(labels).values()):
        shades = LEG_SHADES[min(i, len(LEG_SHADES) - 1)]
        out.update({lab: shades[min(k, len(shades) - 1)] for k, lab in enumerate(joints)})
    return out


def signals(labels, legs=("L", "R")) -> dict[str, tuple[str, str, str, bool]]:
    """entity -> (column of timeseries.parquet, unit, description, wrap to [0, 2 pi)) for joints ``labels``."""
    out: dict[str, tuple[str, str, str, bool]] = {}
    for j in labels:
        out[f"signals/{j}/angle_rad/desired"] = (f"des_{j}", "rad", f"{j} desired angle (DMP output)", False)
        out[f"signals/{j}/angle_rad/actual"] = (f"q_{j}", "rad", f"{j} measured angle", False)
        out[f"signals/{j}/torque_Nm"] = (f"tau_{j}", "N m", f"{j} PD torque", False)
        out[f"signals/{j}/phase_rad"] = (f"phi_{j}", "rad", f"{j} oscillator phase mod 2 pi", True)
    out.update({
        "cpg/omega_ref_rad_s": ("omega_ref", "rad/s", "reference frequency omega", False),
        "cpg/phi_ref_rad": ("phi_ref", "rad", "reference phase mod 2 pi", True),
    })
    side = {"L": "left", "R": "right"}
    out.update({f"contact/touch_{leg}_N": (f"touch_{leg}", "N", f"{side.get(leg, leg)} foot touch force", False)
                for leg in legs})
    out.update({
        "torso/x_m": ("torso_x", "m", "torso x (boom slide)", False),
        "torso/z_m": ("torso_z", "m", "hip height above the floor", False),
        "torso/pitch_rad": ("torso_pitch", "rad", "torso pitch (+ = leaning forward)", False),
        "push/force_N": ("push_n", "N", "horizontal push on the torso (+ = forward)", False),
    })
    return out


def link_style(model=None, links=LINKS) -> tuple[np.ndarray, np.ndarray]:
    """Radii and RGBA colors of the links, from the model's geoms if given (``links``: skeleton_links)."""
    if model is None:
        return np.array(DEFAULT_RADII, np.float32), np.array([(*c, 255) for c in DEFAULT_COLORS], np.uint8)
    radii = np.full(len(links), 0.01, np.float32)
    colors = np.full((len(links), 4), 255, np.uint8)
    for i, (_, g, _, _) in enumerate(links):
        if g >= 0:
            radii[i] = model.geom_size[g, 0]
            colors[i] = np.round(np.asarray(model.geom_rgba[g]) * 255)
    return radii, colors


def capsules(points: np.ndarray, links=LINKS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Start points (n, k, 3), quaternions xyzw (n, k, 4) and lengths (n, k) of the links.

    A rerun capsule runs from its translation along its local +z for its length; the
    robot is planar (links in x-z), so each rotation is about y by atan2(dx, dz). The
    thighs (the legs' links from the hip, point 1) start at the hip at their leg's y (the hip point is the
    torso's centre line).
    """
    a = points[:, [s for _, _, s, _ in links]].copy()
    b = points[:, [e for _, _, _, e in links]]
    thighs = [k for k, (_, _, s, _) in enumerate(links) if k > 0 and s == 1]
    a[:, thighs, 1] = b[:, thighs, 1]
    d = b - a
    theta = np.arctan2(d[..., 0], d[..., 2])
    quat = np.zeros(theta.shape + (4,))
    quat[..., 1] = np.sin(theta / 2)
    quat[..., 3] = np.cos(theta / 2)
    return a, quat, np.linalg.norm(d, axis=-1)


def floor_tiles(x_min: float, x_max: float, tile: float = 0.25, half_width: float = 0.3):
    """A checker floor (centres, half sizes, colors) covering [x_min, x_max] at z <= 0."""
    k = np.arange(np.floor(x_min / tile), np.ceil(x_max / tile))
    centers = np.column_stack([(k + 0.5) * tile, np.zeros_like(k), np.full_like(k, -0.005)])
    half = np.tile([tile / 2, half_width, 0.005], (k.size, 1))
    colors = np.where((k % 2 == 0)[:, None], [[205, 205, 205, 255]], [[170, 170, 170, 255]]).astype(np.uint8)
    return centers, half, colors


def ground_boxes(model) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The terrain's boxes in the model (bipedcli.robot.terrain: terrain_*, seesaw_*), at the model's rest pose:
    centres (k, 3), half sizes (k, 3), quaternions xyzw (k, 4), RGBA colors (k, 4)."""

    d = mujoco.MjData(model)
    mujoco.mj_kinematics(model, d)
    ids = [g for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
           and (model.geom(g).name.startswith(("terrain_", "seesaw_")))]
    centers = np.array([d.geom_xpos[g] for g in ids]).reshape(-1, 3)
    half = np.array([model.geom_size[g] for g in ids]).reshape(-1, 3)
    quat = np.empty((len(ids), 4))
    for k, g in enumerate(ids):
        q = np.empty(4)
        mujoco.mju_mat2Quat(q, d.geom_xmat[g])
        quat[k] = (q[1], q[2], q[3], q[0])
    colors = np.array([np.round(model.geom_rgba[g] * 255) for g in ids], np.uint8).reshape(-1, 4)
    return centers, half, quat, colors


def floor_height(model) -> float:
    """z of the floor plane (lowered below the start for a step down or a descent)."""
    try:
        return float(model.geom("floor").pos[2])
    except KeyError:
        return 0.0


def blueprint(labels) -> rrb.Blueprint:
    """The robot in 3D beside desired vs actual joint angles (a row per joint kind, a view per leg), torques,
    and the CPG (cf. the paper's Fig. 2-3); ``labels``: the joints' labels."""
    import rerun.blueprint as rrb  # here, not at import: rerun takes 0.4 s to import

    JOINTS = list(labels)
    window = rrb.VisibleTimeRange(TIMELINE, start=rrb.TimeRangeBoundary.cursor_relative(seconds=-4.0),
                                  end=rrb.TimeRangeBoundary.cursor_relative(seconds=0.5))

    def series(name: str, contents: list[str], rng=None) -> rrb.TimeSeriesView:
        return rrb.TimeSeriesView(name=name, origin="/", contents=contents, time_ranges=[window],
                                  axis_y=rrb.ScalarAxis(range=rng) if rng else None)

    def angles(j: str) -> rrb.TimeSeriesView:
        return series(f"{j} angle (rad): desired vs actual", [f"/signals/{j}/angle_rad/**"])

    robot = rrb.Spatial3DView(
        name="robot", origin="/", contents=["/robot/**", "/world/**"],
        eye_controls=rrb.EyeControls3D(position=[0.0, -1.3, 0.35], look_target=[0.0, 0.0, 0.25],
                                       eye_up=[0.0, 0.0, 1.0], tracking_entity="/robot/links"),
        line_grid=rrb.LineGrid3D(visible=False))
    kinds = list(dict.fromkeys(j.split("_", 1)[1] for j in JOINTS))
    rows = [rrb.Horizontal(*[angles(j) for j in JOINTS if j.split("_", 1)[1] == k]) for k in kinds]
    joints = rrb.Vertical(*rows,
                          series("joint torques (N m)", [f"/signals/{j}/torque_Nm" for j in JOINTS]),
                          rrb.Horizontal(series("omega_ref (rad/s)", ["/cpg/omega_ref_rad_s"]),
                                         series("phases mod 2 pi (rad)",
                                                ["/cpg/phi_ref_rad"] + [f"/signals/{j}/phase_rad" for j in JOINTS],
                                                (0.0, 2 * np.pi))),
                          row_shares=[1] * (len(rows) + 2), name="joints and CPG")
    body = rrb.Vertical(series("foot touch force (N)", ["/contact/**"]),
                        series("torso x, hip height (m)", ["/torso/x_m", "/torso/z_m"]),
                        series("torso pitch (rad)", ["/torso/pitch_rad"]),
                        series("push (N), step period (s)", ["/push/**", "/events/step_period_s"]),
                        rrb.TextLogView(name="heel strikes", origin="/events/heel_strike"),
                        name="contacts and torso")
    return rrb.Blueprint(rrb.Horizontal(rrb.Vertical(robot, rrb.TextDocumentView(origin="/about", name="about"),
                                                     row_shares=[4, 1]),
                                        rrb.Tabs(joints, body), column_shares=[2, 3]),
                         collapse_panels=True)


ABOUT = """# bipedcli walk

A planar biped (the paper's 5-link, or the model given; its links drawn from the model's geometry) walking
under rhythmic DMPs on coupled oscillators (Nakanishi et al. 2004).
Time line `time` in simulated seconds. Units are in the entity paths (`angle_rad`, `torque_Nm`,
`omega_ref_rad_s`, `touch_L_N`, ...) and in the series names. Angles: hip and knee flexion
positive, ankle dorsiflexion positive; torso pitch positive = leaning forward. Desired = the DMP outputs (before the CPG
starts: the scripted first step).
"""


def _log_links(rec, idx, local: np.ndarray, model) -> None:
    """The links as capsules (the model's ``skeleton_links``), in the robot frame, at every time step."""
    import rerun as rr  # here, not at import: rerun takes 0.4 s to import

    n = local.shape[0]
    links = skeleton_links(model) if model is not None else LINKS
    start, quat, length = capsules(local, links)
    radii, colors = link_style(model, links)
    k = len(links)
    rec.log("robot/links", rr.Capsules3D.from_fields(colors=colors, labels=[name for name, *_ in links],
                                                    show_labels=False, fill_mode=rr.components.FillMode.Solid),
            static=True)
    rec.send_columns("robot/links", indexes=idx,
                     columns=rr.Capsules3D.columns(translations=start.reshape(-1, 3), quaternions=quat.reshape(-1, 4),
                                                   lengths=length.reshape(-1),
                                                   radii=np.tile(radii, n)).partition(np.full(n, k)))


def write_rrd(path: Path, ts: pd.DataFrame, points: np.ndarray, steps: pd.DataFrame, model=None,
              app_id: str = "bipedcli_walk") -> None:
    """Write the walk to ``path``: ``ts`` (timeseries.parquet's rows), ``points`` (n, 6, 3) from
    ``robot.skeleton``, ``steps`` (steps.parquet's rows); ``model`` (MjModel) gives the link radii and colors."""
    import rerun as rr  # here, not at import: rerun takes 0.4 s to import

    labels = joint_labels(ts.columns)
    legs = list(_legs(labels))
    rec = rr.RecordingStream(app_id)
    rec.save(str(path), default_blueprint=blueprint(labels))
    t = ts["time_s"].to_numpy(dtype=float)
    n = t.size
    idx = [rr.TimeColumn(TIMELINE, duration=t)]
    rec.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    rec.log("about", rr.TextDocument(ABOUT, media_type=rr.MediaType.MARKDOWN), static=True)
    # the robot: a frame that moves with the torso along x, the links as capsules and the joints as points in it
    x = points[:, 1, 0].copy() if n else np.zeros(0)
    local = points - np.stack([x, np.zeros(n), np.zeros(n)], axis=-1)[:, None, :]
    rec.send_columns("robot", indexes=idx,
                     columns=rr.Transform3D.columns(translation=np.column_stack([x, np.zeros(n), np.zeros(n)])))
    _log_links(rec, idx, local, model)
    m = points.shape[1]
    rec.log("robot/joints", rr.Points3D.from_fields(radii=np.resize(JOINT_POINT_RADII, m),
                                                    colors=np.resize(JOINT_POINT_COLORS, (m, 3))), static=True)
    rec.send_columns("robot/joints", indexes=idx,
                     columns=rr.Points3D.columns(positions=local.reshape(-1, 3)).partition(np.full(n, m)))
    xs = points[..., 0] if n else np.zeros((1, 1))
    centers, half, tile_colors = floor_tiles(float(xs.min()) - 0.5, float(xs.max()) + 0.5)
    if model is not None:
        centers[:, 2] += floor_height(model)
    rec.log("world/floor", rr.Boxes3D(centers=centers, half_sizes=half, colors=tile_colors,
                                      fill_mode=rr.components.FillMode.Solid), static=True)
    if model is not None:
        gc, gh, gq, gcol = ground_boxes(model)
        if len(gc):
            # the long level boxes of a slope or step: only the stretch the robot walked is drawn
            lo, hi = float(xs.min()) - 1.0, float(xs.max()) + 1.0
            a, b = np.maximum(gc[:, 0] - gh[:, 0], lo), np.minimum(gc[:, 0] + gh[:, 0], hi)
            flat = np.abs(gq[:, 1]) < 1e-12
            keep = b > a
            gc, gh = gc.copy(), gh.copy()
            gc[flat, 0] = np.where(flat & keep, (a + b) / 2, gc[:, 0])[flat]
            gh[flat, 0] = np.where(flat & keep, (b - a) / 2, gh[:, 0])[flat]
            rec.log("world/terrain", rr.Boxes3D(centers=gc[keep], half_sizes=gh[keep], quaternions=gq[keep],
                                                colors=gcol[keep], fill_mode=rr.components.FillMode.Solid),
                    rr.AnyValues(unit="m", description="terrain: boxes whose top faces are the ground"), static=True)
    # the signals, one scalar series each, with the unit in the path, the series name and a static 'unit' value
    colors_of = joint_colors(labels)
    for ent, (col, unit, what, wrap) in signals(labels, legs).items():
        vals = ts[col].to_numpy(dtype=float)
        if wrap:
            vals = np.mod(vals, 2 * np.pi)
        joint = ent.split("/")[1] if ent.startswith("signals/") else None
        color = colors_of[joint] if joint else None
        if ent.endswith("/desired"):
            style = rr.SeriesLines(names=f"{joint} desired ({unit})", colors=(150, 150, 150), widths=2.5)
        else:
            style = rr.SeriesLines(names=f"{what} ({unit})", colors=color, widths=1.5)
        rec.log(ent, style, rr.AnyValues(unit=unit, description=what, column=col), static=True)
        rec.send_columns(ent, indexes=idx, columns=rr.Scalars.columns(scalars=vals))
    if len(steps):
        st = steps["time_s"].to_numpy(dtype=float)
        sidx = [rr.TimeColumn(TIMELINE, duration=st)]
        legs = steps["leg"].tolist()
        rec.send_columns("events/heel_strike", indexes=sidx,
                         columns=rr.TextLog.columns(text=[f"{leg} heel strike" for leg in legs]))
        rec.log("events/step_period_s", rr.SeriesPoints(names="step period (s)", marker_sizes=3.0),
                rr.AnyValues(unit="s", description="time since the other leg's heel strike", column="step_period_s"),
                static=True)
        rec.send_columns("events/step_period_s", indexes=sidx,
                         columns=rr.Scalars.columns(scalars=steps["step_period_s"].to_numpy(dtype=float,
                                                                                           na_value=np.nan)))
    rec.flush()
