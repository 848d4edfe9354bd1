"""Snapshots of one step, like the paper's Fig. 4 (15 frames per second), rendered headless.

MuJoCo's renderer (EGL, or osmesa) draws each recorded state, with the terrain of the
model (``bipedcli.robot.terrain``); where no OpenGL is available the robot is drawn as a stick
figure from the same states instead, over the ground's profile (the top faces of the
terrain's boxes and the floor).
"""

from __future__ import annotations

import mujoco
import numpy as np

from bipedcli.graphics.plots import plt, to_png
from bipedcli.graphics.recording import floor_height, ground_boxes
from bipedcli.robot.description import describe
from bipedcli.robot.model import skeleton_chains


#: the bundled robots' hip height (m): the frames are framed for it, and scaled up for a taller robot
FRAMED_HEIGHT_M = 0.4


def robot_scale(model) -> float:
    """How much larger than the bundled robots the model is (its torso's height at the start over
    FRAMED_HEIGHT_M; at least 1): Gymnasium's Walker2d (torso at 1.25 m) is framed 3.1 times wider."""
    z = float(model.body_pos[model.body(describe(model).torso).id][2])  # at the model's reference pose
    return max(1.0, z / FRAMED_HEIGHT_M)


#: drawn without shadows and the floor's reflection: on a machine without a GPU (Mesa's software OpenGL) they are
#: most of a frame's cost (67 ms against 11 ms for a 300 x 300 frame of the bundled robot), and a walk renders its
#: filmstrip every time
PLAIN_SCENE = (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION)


def frame_times(t_start: float, t_end: float, fps: float = 15.0) -> np.ndarray:
    return np.arange(t_start, t_end + 1e-9, 1.0 / fps)


def _render(model, qpos_rows: np.ndarray, width: int = 300, height: int = 300) -> list[np.ndarray]:
    d = mujoco.MjData(model)
    renderer = mujoco.Renderer(model, height, width)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    s = robot_scale(model)
    cam.azimuth, cam.elevation, cam.distance = 90.0, -5.0, 0.9 * s
    frames = []
    adr = [model.jnt_qposadr[model.joint(n).id] for n in describe(model).qpos_names]
    try:
        for q in qpos_rows:
            d.qpos[adr] = q  # the robot's joints by name (a seesaw's hinge stays at its rest angle)
            mujoco.mj_forward(model, d)
            cam.lookat[:] = (q[0], 0.0, 0.2 * s)
            renderer.update_scene(d, camera=cam)
            for flag in PLAIN_SCENE:
                renderer.scene.flags[flag] = False
            frames.append(renderer.render().copy())
    finally:
        renderer.close()
    return frames


def ground_lines(model) -> list[np.ndarray]:
    """The ground's profile in x-z: the floor and the top face of each terrain box, as (2, 2) segments."""

    out = [np.array([[-50.0, floor_height(model)], [50.0, floor_height(model)]])]
    centers, half, quat, _ = ground_boxes(model)
    for c, h, q in zip(centers, half, quat):
        a = 2 * np.arctan2(q[1], q[3])  # rotation about y
        u = np.array([np.cos(a), -np.sin(a)])  # the box's x axis in (x, z)
        n = np.array([np.sin(a), np.cos(a)])  # its z axis
        mid = np.array([c[0], c[2]]) + h[2] * n
        out.append(np.array([mid - h[0] * u, mid + h[0] * u]))
    return out


def filmstrip_png(model, times: np.ndarray, qpos_rows: np.ndarray, points: np.ndarray, title: str) -> tuple[bytes, str]:
    """PNG of the frames side by side; returns (png, "mujoco" | "stick figure")."""
    n = len(times)
    try:
        frames = _render(model, qpos_rows)
        how = "mujoco"
    except Exception:  # no OpenGL context on this machine: draw the same states as stick figures
        frames, how = None, "stick figure"
    lines = ground_lines(model) if frames is None else []
    chains = skeleton_chains(describe(model))
    feet = [c[-1] for c in chains]
    k0 = 2 + sum(len(c) - 1 for c in chains)  # skeleton's heel and toe points (robot.model.soles) from here
    s = robot_scale(model)
    fig, axes = plt.subplots(1, n, figsize=(2.2 * n, 2.6))
    axes = np.atleast_1d(axes)
    for k, ax in enumerate(axes):
        if frames is not None:
            ax.imshow(frames[k])
        else:
            p = points[k]
            x0 = p[1, 0]
            for idx, color in zip([[0, 1], *chains], ("tab:brown", "tab:blue", "tab:red", "tab:green")):
                ax.plot(p[idx, 0] - x0, p[idx, 2], "-o", color=color, lw=3, ms=4)
            for i, color in zip(range(k0, p.shape[0] - 1, 2), ("tab:blue", "tab:red")):  # the soles, heel to toe
                ax.plot(p[[i, i + 1], 0] - x0, p[[i, i + 1], 2], "-", color=color, lw=3)
            for seg in lines:
                ax.plot(seg[:, 0] - x0, seg[:, 1], color="k", lw=1)
            ax.set_xlim(-0.3 * s, 0.3 * s)
            lo = min(-0.02 * s, float(p[feet, 2].min()) - 0.04 * s)  # below the feet (lower than the start on a descent)
            ax.set_ylim(lo, lo + 0.54 * s)
            ax.set_aspect("equal")
        ax.set_title(f"t = {times[k]:.2f} s", fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return to_png(fig, dpi=100), how
