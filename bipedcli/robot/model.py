"""The planar 5-link biped in MuJoCo (paper, Section 2): model loading and named accessors.

``models/biped5.xml`` is the source of truth; the few parameters that live in the
config (boom pitch spring, knee gear, torque limit, friction, contact stiffness,
timestep) are applied with ``mujoco.MjSpec`` before compiling.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from bipedcli.infra.errors import BipedError
from bipedcli.infra.files import check_input
from bipedcli.infra.paths import MODELS
from bipedcli.settings.config import PDConfig, RobotConfig, TerrainConfig

DEFAULT_MODEL = MODELS / "biped5.xml"
ROOT_JOINTS = ("rootx", "rootz", "rooty")  # the boom: torso x, z and pitch
LEG_JOINTS = ("hip_l", "knee_l", "hip_r", "knee_r")  # the CPG's order: L_HIP, L_KNEE, R_HIP, R_KNEE
FEET = ("foot_l", "foot_r")
LINK_BODIES = ("torso", "thigh_l", "shank_l", "thigh_r", "shank_r")


def build_model(cfg: RobotConfig, timestep: float = 0.001, pd: PDConfig | None = None,
                terrain: TerrainConfig | None = None) -> mujoco.MjModel:
    """The MJCF with the config's robot parameters and, given ``terrain`` (not flat or not the default
    surface), the ground of ``bipedcli.robot.terrain`` (flat ground with the default surface: the file's floor)."""
    path = Path(cfg.model) if cfg.model else DEFAULT_MODEL
    check_input(path, "robot model")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception as exc:  # mujoco raises a bare ValueError with the parser message
        raise BipedError(f"robot model {path} cannot be read: {str(exc).splitlines()[0]}") from None
    spec.option.timestep = timestep
    names = {j.name for j in spec.joints}
    missing = [n for n in (*ROOT_JOINTS, *LEG_JOINTS) if n not in names]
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
    if terrain is not None and (terrain.kind != "flat" or terrain.surface != "default"):
        from bipedcli.robot import terrain as ground

        if "floor" not in {g.name for g in spec.geoms}:
            raise BipedError(f"robot model {path} has no geom 'floor' (the terrain is built around it)")
        ground.build(spec, terrain, cfg)  # the ground's geoms, with the surface's friction and softness
        friction, timeconst = ground.surface_of(terrain, cfg)
        for g in spec.geoms:
            if g.name in FEET:
                g.friction[0] = friction
                g.solref[:] = (timeconst, 1.0)
    model = spec.compile()
    missing = _missing(model)
    if missing:
        raise BipedError(f"robot model {path} lacks what the controller needs: {', '.join(missing)}")
    return model


def _missing(model: mujoco.MjModel) -> list[str]:
    """What the loop needs from the MJCF and the model lacks: 'joint hip_l', 'touch sensor foot_l', ..."""
    need = [(mujoco.mjtObj.mjOBJ_JOINT, "joint", n) for n in (*ROOT_JOINTS, *LEG_JOINTS)]
    need += [(mujoco.mjtObj.mjOBJ_ACTUATOR, "actuator", n) for n in LEG_JOINTS]
    need += [(mujoco.mjtObj.mjOBJ_SENSOR, "touch sensor", n) for n in FEET]
    need += [(mujoco.mjtObj.mjOBJ_SITE, "site", n) for n in FEET]
    need += [(mujoco.mjtObj.mjOBJ_GEOM, "geom", n) for n in FEET]
    need += [(mujoco.mjtObj.mjOBJ_BODY, "body", n) for n in LINK_BODIES]
    out = []
    for obj, what, name in need:
        i = mujoco.mj_name2id(model, obj, name)
        if i < 0 or (what == "touch sensor" and model.sensor_type[i] != mujoco.mjtSensor.mjSENS_TOUCH):
            out.append(f"{what} '{name}'")
    return out


class Biped:
    """MjModel + MjData with the biped's named quantities (cf. dm_control's walker Physics).

    Index constants, from the names in the MJCF (never from declaration order):
    ``qpos_x``, ``qpos_z``, ``qpos_pitch`` (the boom), ``joint_qpos`` / ``joint_qvel`` /
    ``actuator_ids`` (the CPG's joint order L_HIP, L_KNEE, R_HIP, R_KNEE), ``touch_adr``
    and ``foot_site`` (left, right), ``torso_body``.
    """

    def __init__(self, model: mujoco.MjModel):
        missing = _missing(model)
        if missing:
            raise BipedError(f"robot model lacks what the controller needs: {', '.join(missing)}")
        self.model = model
        self.data = mujoco.MjData(model)
        m = model
        jid = [m.joint(n).id for n in (*ROOT_JOINTS, *LEG_JOINTS)]
        self.qpos_adr = np.array([m.jnt_qposadr[j] for j in jid])
        self.qvel_adr = np.array([m.jnt_dofadr[j] for j in jid])
        # the loop and the analyses here use these names; the recorded timeseries is turned back
        # into qpos rows positionally elsewhere (walk.qpos_rows, filmstrip), hence this check
        if not (np.array_equal(self.qpos_adr, np.arange(7)) and np.array_equal(self.qvel_adr, np.arange(7))):
            raise BipedError("robot model: joints must be rootx, rootz, rooty, hip_l, knee_l, hip_r, knee_r in order")
        self.qpos_x, self.qpos_z, self.qpos_pitch = (int(a) for a in self.qpos_adr[:3])
        self.joint_qpos = [int(a) for a in self.qpos_adr[3:]]
        self.joint_qvel = [int(a) for a in self.qvel_adr[3:]]
        self.actuator_ids = [m.actuator(n).id for n in LEG_JOINTS]
        self.gear = np.array([m.actuator_gear[i, 0] for i in self.actuator_ids])
        self.torque_limit = np.array([m.actuator_forcerange[i, 1] for i in self.actuator_ids]) * self.gear
        # ctrl = (kp y + kd dy/dt) / g: the servo's gains seen from the controller
        self.ctrl_kp = -m.actuator_biasprm[self.actuator_ids, 1] * self.gear
        self.ctrl_kd = -m.actuator_biasprm[self.actuator_ids, 2] * self.gear
        self.touch_adr = [int(m.sensor_adr[m.sensor(n).id]) for n in FEET]
        self.foot_site = [m.site(n).id for n in FEET]
        self.torso_body = m.body("torso").id
        self.link_bodies = [m.body(n).id for n in LINK_BODIES]

    # ---- named accessors
    @property
    def joint_angles(self) -> np.ndarray:
        """L_HIP, L_KNEE, R_HIP, R_KNEE (rad)."""
        return self.data.qpos[self.joint_qpos].copy()

    @property
    def joint_velocities(self) -> np.ndarray:
        return self.data.qvel[self.joint_qvel].copy()

    @property
    def torso_pose(self) -> np.ndarray:
        """x (m), z (m), pitch (rad, positive = forward lean)."""
        return self.data.qpos[[self.qpos_x, self.qpos_z, self.qpos_pitch]].copy()

    def foot_positions(self) -> np.ndarray:
        return self.data.site_xpos[self.foot_site][:, [0, 2]].copy()

    def touch_forces(self) -> np.ndarray:
        """Normal force on the left and right foot (N)."""
        return self.data.sensordata[self.touch_adr].copy()

    def set_posture(self, hip_l: float, knee_l: float, hip_r: float, knee_r: float, pitch: float = 0.0) -> None:
        """Place the robot at rest in this posture with its lowest foot on the ground."""
        d = self.data
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        d.qpos[self.qpos_pitch] = pitch
        d.qpos[self.joint_qpos] = (hip_l, knee_l, hip_r, knee_r)
        mujoco.mj_kinematics(self.model, d)
        radius = self.model.geom_size[self.model.geom(FEET[0]).id, 0]
        lowest = min(d.site_xpos[s, 2] for s in self.foot_site) - radius
        d.qpos[self.qpos_z] = -lowest
        mujoco.mj_forward(self.model, d)


SKELETON_POINTS = ("torso_top", "hip", "knee_l", "foot_l", "knee_r", "foot_r")


def skeleton(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """World positions (n, 6, 3) of the torso top, hip, knees and foot centres for each row of qpos (n, 7).

    A row holds rootx, rootz, rooty, hip_l, knee_l, hip_r, knee_r (placed into mjData by name).
    """
    d = mujoco.MjData(model)
    adr = [model.jnt_qposadr[model.joint(n).id] for n in (*ROOT_JOINTS, *LEG_JOINTS)]
    torso, kl, kr = (model.body(n).id for n in ("torso", "shank_l", "shank_r"))
    fl, fr = model.site("foot_l").id, model.site("foot_r").id
    top = np.array([0.0, 0.0, 0.1])
    out = np.empty((qpos.shape[0], len(SKELETON_POINTS), 3))
    for i, q in enumerate(qpos):
        d.qpos[adr] = q
        mujoco.mj_kinematics(model, d)
        hip = d.xpos[torso]
        out[i, 0] = hip + d.xmat[torso].reshape(3, 3) @ top
        out[i, 1] = hip
        out[i, 2], out[i, 3] = d.xpos[kl], d.site_xpos[fl]
        out[i, 4], out[i, 5] = d.xpos[kr], d.site_xpos[fr]
    return out
