"""The planar 5-link biped in MuJoCo (paper, Section 2): model loading and named accessors.

``models/biped5.xml`` is the source of truth; the few parameters that live in the
config (boom pitch spring, knee gear, torque limit, friction, contact stiffness,
timestep) are applied with ``mujoco.MjSpec`` before compiling.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from .config import PDConfig, RobotConfig
from .errors import BipedError
from .paths import MODELS

DEFAULT_MODEL = MODELS / "biped5.xml"
LEG_JOINTS = ("hip_l", "knee_l", "hip_r", "knee_r")  # the CPG's order: L_HIP, L_KNEE, R_HIP, R_KNEE
FEET = ("foot_l", "foot_r")
LINK_BODIES = ("torso", "thigh_l", "shank_l", "thigh_r", "shank_r")


def build_model(cfg: RobotConfig, timestep: float = 0.001, pd: PDConfig | None = None) -> mujoco.MjModel:
    path = Path(cfg.model) if cfg.model else DEFAULT_MODEL
    if not path.is_file():
        raise BipedError(f"robot model not found: {path}")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception as exc:  # mujoco raises a bare ValueError with the parser message
        raise BipedError(f"robot model {path} cannot be read: {str(exc).splitlines()[0]}") from None
    spec.option.timestep = timestep
    names = {j.name for j in spec.joints}
    missing = [n for n in ("rootx", "rootz", "rooty", *LEG_JOINTS) if n not in names]
    if missing:
        raise BipedError(f"robot model {path} has no joint '{missing[0]}'")
    pitch = spec.joint("rooty")
    pitch.stiffness[0] = cfg.boom_pitch_stiffness
    pitch.damping[0] = cfg.boom_pitch_damping
    pd = pd or PDConfig()
    for act in spec.actuators:
        knee = act.name.startswith("knee")
        g = cfg.knee_gear if knee else 1.0
        kp, kd = (pd.kp_knee, pd.kd_knee) if knee else (pd.kp_hip, pd.kd_hip)
        act.gear[0] = g
        act.gainprm[0] = 1.0
        act.biasprm[:3] = (0.0, -kp / g**2, -kd / g**2)
        act.forcerange[:] = (-cfg.motor_torque_limit_nm, cfg.motor_torque_limit_nm)
    for g in spec.geoms:
        if g.name in FEET or g.name == "floor":
            g.friction[0] = cfg.foot_friction
            g.solref[:] = (cfg.contact_timeconst_s, 1.0)
    return spec.compile()


class Biped:
    """MjModel + MjData with the biped's named quantities (cf. dm_control's walker Physics)."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.data = mujoco.MjData(model)
        m = model
        jid = [m.joint(n).id for n in ("rootx", "rootz", "rooty", *LEG_JOINTS)]
        self.qpos_adr = np.array([m.jnt_qposadr[j] for j in jid])
        self.qvel_adr = np.array([m.jnt_dofadr[j] for j in jid])
        # the model's joints are in this order in qpos/qvel, so plain slices work in the loop
        if not (np.array_equal(self.qpos_adr, np.arange(7)) and np.array_equal(self.qvel_adr, np.arange(7))):
            raise BipedError("robot model: joints must be rootx, rootz, rooty, hip_l, knee_l, hip_r, knee_r in order")
        self.actuator_ids = [m.actuator(n).id for n in LEG_JOINTS]
        if self.actuator_ids != [0, 1, 2, 3]:
            raise BipedError("robot model: actuators must be hip_l, knee_l, hip_r, knee_r in order")
        self.gear = np.array([m.actuator_gear[i, 0] for i in self.actuator_ids])
        self.torque_limit = np.array([m.actuator_forcerange[i, 1] for i in self.actuator_ids]) * self.gear
        # ctrl = (kp y + kd dy/dt) / g: the servo's gains seen from the controller
        self.ctrl_kp = -m.actuator_biasprm[self.actuator_ids, 1] * self.gear
        self.ctrl_kd = -m.actuator_biasprm[self.actuator_ids, 2] * self.gear
        self.touch_adr = [m.sensor_adr[m.sensor(n).id] for n in FEET]
        self.foot_site = [m.site(n).id for n in FEET]
        self.torso_body = m.body("torso").id
        self.link_bodies = [m.body(n).id for n in LINK_BODIES]

    # ---- named accessors (not for the inner loop)
    @property
    def joint_angles(self) -> np.ndarray:
        return self.data.qpos[3:7].copy()

    @property
    def torso_pose(self) -> np.ndarray:
        """x (m), z (m), pitch (rad, positive = forward lean)."""
        return self.data.qpos[0:3].copy()

    def foot_positions(self) -> np.ndarray:
        return self.data.site_xpos[self.foot_site][:, [0, 2]].copy()

    def set_posture(self, hip_l: float, knee_l: float, hip_r: float, knee_r: float, pitch: float = 0.0) -> None:
        """Place the robot at rest in this posture with its lowest foot on the ground."""
        d = self.data
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        d.qpos[2:7] = (pitch, hip_l, knee_l, hip_r, knee_r)
        mujoco.mj_kinematics(self.model, d)
        radius = self.model.geom_size[self.model.geom("foot_l").id, 0]
        lowest = min(d.site_xpos[s, 2] for s in self.foot_site) - radius
        d.qpos[1] = -lowest
        mujoco.mj_forward(self.model, d)


SKELETON_POINTS = ("torso_top", "hip", "knee_l", "foot_l", "knee_r", "foot_r")


def skeleton(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """World positions (n, 6, 3) of the torso top, hip, knees and foot centres for each row of qpos (n, 7)."""
    d = mujoco.MjData(model)
    torso, kl, kr = (model.body(n).id for n in ("torso", "shank_l", "shank_r"))
    fl, fr = model.site("foot_l").id, model.site("foot_r").id
    top = np.array([0.0, 0.0, 0.1])
    out = np.empty((qpos.shape[0], len(SKELETON_POINTS), 3))
    for i, q in enumerate(qpos):
        d.qpos[:] = q
        mujoco.mj_kinematics(model, d)
        hip = d.xpos[torso]
        out[i, 0] = hip + d.xmat[torso].reshape(3, 3) @ top
        out[i, 1] = hip
        out[i, 2], out[i, 3] = d.xpos[kl], d.site_xpos[fl]
        out[i, 4], out[i, 5] = d.xpos[kr], d.site_xpos[fr]
    return out
