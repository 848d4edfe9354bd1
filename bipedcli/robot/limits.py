"""The learned trajectory against the model's joint ranges: a warning naming the joint and by how much.

MuJoCo's joint limits are constraints: a desired angle beyond them is not reached (the PD pushes into the
limit). The walk goes on, but the gait is not the learned one there; the warning says where, so that an
offset (cpg.<kind>_offset_rad, robot.zeros) or the first step's angles can be moved."""

from __future__ import annotations

import math

import mujoco
import numpy as np

#: an excess below this (rad) is not worth a warning
LIMIT_TOLERANCE_RAD = 1e-3


def range_excess(model: mujoco.MjModel, bot, lo_hi: np.ndarray, what: str) -> list[str]:
    """``lo_hi`` (joints x 2): each joint's lowest and highest desired angle in the paper's convention; one line per
    joint whose model range (jnt_range, where limited) they leave, by how much (rad and degrees)."""
    out = []
    desc, act = bot.desc, bot.act
    for i, name in enumerate(desc.joint_names):
        j = model.joint(name).id
        if not model.jnt_limited[j]:
            continue
        a, b = sorted(act.sign[i] * float(x) + act.zero[i] for x in lo_hi[i])  # the model's angles
        lo, hi = (float(x) for x in model.jnt_range[j])
        over = max(lo - a, b - hi, 0.0)
        if over > LIMIT_TOLERANCE_RAD:
            side = f"below its {lo:+.3f}" if lo - a >= b - hi else f"above its {hi:+.3f}"
            out.append(f"{what} takes joint '{name}' ({desc.joints[i].label}) {over:.3f} rad "
                       f"({math.degrees(over):.1f} deg) {side} rad limit: it stops at the limit there")
    return out
