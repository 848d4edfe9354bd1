"""How the controller's PD reaches the joints: the model's actuators, the joints' signs and zero positions.

The controller works in the paper's joint convention (hip and knee flexion positive, ankle dorsiflexion
positive, 0 = the leg straight under the torso). A model's joint angle q relates to it by a sign and a zero
position per joint, ``q_paper = sign (q - zero)``: from the model's custom text ``bipedcli.signs`` /
``bipedcli.zeros`` (``"knee=-1 thigh_joint=1"``: by kind or by joint name, the name winning), which
``robot.signs`` / ``robot.zeros`` of the config write at build time; default sign 1, zero 0.

Two kinds of actuator (told apart by the model's own, per joint):

* a **servo** (``biastype="affine"``: the bundled models' ``<general>``): MuJoCo closes the PD, the controller
  sends ``ctrl = (kp y + kd dy/dt) / gear``; build_model sets its gains from pd.* (and a sign through the gear);
* a **torque motor** (``<motor>``, no bias: Gymnasium's, dm_control's): the controller computes the paper's PD
  ``tau = kp (y - q) + kd (dy/dt - dq/dt)`` (q in the paper's convention) and sends
  ``ctrl = sign tau / (gear gain)``, clipped to the actuator's ctrlrange (the motor's limits honoured).

The joint's actuator is the one named as the joint, else the one whose transmission is the joint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from bipedcli.infra.errors import BipedError

SIGNS_TEXT = "bipedcli.signs"
ZEROS_TEXT = "bipedcli.zeros"


def joint_actuator(model: mujoco.MjModel, joint: str) -> int:
    """The actuator of a joint: named as the joint, else the first whose transmission is it; -1 if none."""
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, joint)
    if i >= 0:
        return i
    j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
    if j < 0:
        return -1
    for a in range(model.nu):
        if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and model.actuator_trnid[a, 0] == j:
            return a
    return -1


def spec_actuator(spec: mujoco.MjSpec, joint: str):
    """The spec's actuator of a joint (named as it, else targeting it), or None."""
    named = [a for a in spec.actuators if a.name == joint]
    if named:
        return named[0]
    return next((a for a in spec.actuators if a.target == joint
                 and a.trntype == mujoco.mjtTrn.mjTRN_JOINT), None)


def is_servo(model: mujoco.MjModel, act: int) -> bool:
    """A PD servo in MuJoCo (an affine bias on length and velocity), not a torque motor."""
    return int(model.actuator_biastype[act]) == int(mujoco.mjtBias.mjBIAS_AFFINE)


def format_frames(values: dict[str, float] | None) -> str | None:
    """``{"knee": -1}`` -> ``"knee=-1"`` (the custom text); None stays None."""
    if not values:
        return None
    return " ".join(f"{k}={float(v)!r}" for k, v in values.items())


def _read(model: mujoco.MjModel, name: str) -> dict[str, float]:
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, name)
    if i < 0:
        return {}
    a, n = model.text_adr[i], model.text_size[i]
    text = bytes(model.text_data[a:a + n]).split(b"\0", 1)[0].decode()
    out = {}
    for pair in text.split():
        k, sep, v = pair.partition("=")
        try:
            out[k] = float(v)
        except ValueError:
            raise BipedError(f"robot model: {name} '{pair}': expected KIND_OR_JOINT=NUMBER") from None
        if not sep or not math.isfinite(out[k]):
            raise BipedError(f"robot model: {name} '{pair}': expected KIND_OR_JOINT=NUMBER")
    return out


def joint_frames(model: mujoco.MjModel, desc) -> tuple[list[float], list[float]]:
    """Each joint's sign and zero (the description's order): by joint name, else by kind, else 1 and 0."""
    signs, zeros = _read(model, SIGNS_TEXT), _read(model, ZEROS_TEXT)
    known = set(desc.kinds) | set(desc.joint_names)
    for name, table in ((SIGNS_TEXT, signs), (ZEROS_TEXT, zeros)):
        bad = [k for k in table if k not in known]
        if bad:
            raise BipedError(f"robot {name.split('.')[1]}: '{bad[0]}' is neither a joint kind nor a joint of the legs "
                             f"(known: {', '.join(sorted(known))})")
    bad = [k for k, v in signs.items() if v not in (1.0, -1.0)]
    if bad:
        raise BipedError(f"robot signs: {bad[0]}={signs[bad[0]]}: a sign is 1 or -1")
    sign = [signs.get(j.name, signs.get(j.kind, 1.0)) for j in desc.joints]
    zero = [zeros.get(j.name, zeros.get(j.kind, 0.0)) for j in desc.joints]
    return sign, zero


@dataclass(frozen=True)
class Actuation:
    """The legs' actuators (description order) and the controller's side of them."""

    actuator_ids: list[int]
    motor: bool  # True: torque motors (the controller's PD); False: MuJoCo servos
    sign: list[float]
    zero: list[float]
    scale: list[float]  # joint torque per unit ctrl: |gear| x gain
    ctrl_lo: list[float]
    ctrl_hi: list[float]
    torque_limit: list[float]  # the largest torque either way at the joint (N m)

    @classmethod
    def of(cls, model: mujoco.MjModel, desc) -> "Actuation":
        ids = [joint_actuator(model, n) for n in desc.joint_names]
        missing = [n for n, a in zip(desc.joint_names, ids) if a < 0]
        if missing:
            raise BipedError(f"robot model lacks what the controller needs: actuator of joint '{missing[0]}'")
        servo = [is_servo(model, a) for a in ids]
        if any(servo) and not all(servo):
            i = servo.index(False)
            raise BipedError(f"robot model: joint '{desc.joint_names[i]}' has a torque motor, others a servo: "
                             "the controller needs one kind for all the legs' joints")
        motor = not servo[0]
        sign, zero = joint_frames(model, desc)
        if not motor and (any(x != 1.0 for x in sign) or any(x != 0.0 for x in zero)):
            raise BipedError("robot signs/zeros: the legs' actuators are MuJoCo servos (biastype affine), whose PD "
                             "acts on the model's angles: signs and zeros need torque motors")
        scale = [abs(float(model.actuator_gear[a, 0])) * (float(model.actuator_gainprm[a, 0]) if motor else 1.0)
                 for a in ids]
        if motor and any(not s > 0 for s in scale):
            i = next(k for k, s in enumerate(scale) if not s > 0)
            raise BipedError(f"robot model: the motor of joint '{desc.joint_names[i]}' has gear x gain {scale[i]}: "
                             "it cannot apply a torque")
        lo, hi = [], []
        for a in ids:
            limited = bool(model.actuator_ctrllimited[a])
            lo.append(float(model.actuator_ctrlrange[a, 0]) if motor and limited else -math.inf)
            hi.append(float(model.actuator_ctrlrange[a, 1]) if motor and limited else math.inf)
        if motor:
            limit = [min(-lo_, hi_) * s for lo_, hi_, s in zip(lo, hi, scale)]
            bad = [i for i, x in enumerate(limit) if not x > 0]
            if bad:
                raise BipedError(f"robot model: the motor of joint '{desc.joint_names[bad[0]]}' has ctrlrange "
                                 f"{lo[bad[0]]:g}..{hi[bad[0]]:g}: it cannot push both ways")
        else:
            limit = [float(model.actuator_forcerange[a, 1]) * s for a, s in zip(ids, scale)]
        return cls(ids, motor, sign, zero, scale, lo, hi, limit)

    def to_paper(self, q: np.ndarray) -> np.ndarray:
        """Model joint angles -> the paper's convention."""
        return np.asarray(self.sign) * (np.asarray(q) - np.asarray(self.zero))

    def to_model(self, q) -> list[float]:
        """The paper's convention -> model joint angles."""
        return [s * x + z for s, x, z in zip(self.sign, q, self.zero)]


def motor_ctrl(kp: float, kd: float, sign: float, zero: float, scale: float, lo: float, hi: float,
               y: float, yd: float, q: float, v: float) -> float:
    """One torque motor's ctrl: the paper's PD at the joint, through the sign and gear, clipped to ctrlrange
    (the C kernel's ``motor_ctrl``: the same operations in the same order)."""
    u = kp * (y - sign * (q - zero)) + kd * (yd - sign * v)
    c = sign * u / scale
    return hi if c > hi else (lo if c < lo else c)
