"""The planar 5-link biped in MuJoCo (paper, Section 2): model loading and named accessors.

``models/biped5.xml`` is the source of truth; the few parameters that live in the
config (boom pitch spring, knee gear, torque limit, friction, contact stiffness,
timestep, PD gains by joint kind) are applied with ``mujoco.MjSpec`` before compiling.
Which joints, feet and bodies those are is the model's description (``description.py``).
"""

from __future__ import annotations

import functools
import logging
from pathlib import Path

import mujoco
import numpy as np

from bipedcli.infra.errors import BipedError
from bipedcli.infra.paths import MODELS
from bipedcli.robot.checks import check_finite, check_joints, check_size, held_warnings, hold, said
from bipedcli.robot import model_source
from bipedcli.robot.actuation import SIGNS_TEXT, ZEROS_TEXT, Actuation, format_frames, spec_actuator
from bipedcli.robot.description import (
    LEGS_TEXT,
    ROOT_JOINTS,
    ROOT_TEXT,
    RobotDescription,
    describe,
    missing_parts,
)
from bipedcli.robot.model_files import model_digest, model_files
from bipedcli.robot.feet import add_foot_sensors
from bipedcli.settings.robot_section import PDConfig, RobotConfig
from bipedcli.settings.config import Config, TerrainConfig

DEFAULT_MODEL = MODELS / "biped5.xml"

_MUJOCO_LOG = logging.getLogger("bipedcli.mujoco")


def _mujoco_warning(message: str) -> None:
    """MuJoCo's warnings go to stderr (through ``logging``), not to MUJOCO_LOG.TXT in the current folder (those
    while a model is read: held, ``checks.held_warnings``)."""
    if not hold(message):
        _MUJOCO_LOG.warning("MuJoCo: %s", message.strip())


mujoco.set_mju_user_warning(_mujoco_warning)


def model_path(model: str | None) -> Path:
    """The MJCF of ``robot.model``: null = models/biped5.xml; a path that exists (or an absolute one) is the
    user's file; else a bundled model of that name (``biped7.xml``, ``biped7`` or ``models/biped7.xml``, from any
    folder: the installed package's copy); ``PACKAGE:PATH`` a file inside an installed Python package, read in place
    (``robot/model_source.py``; BipedError if it is not installed); else the path as given (refused by check_input)."""
    if not model:
        return DEFAULT_MODEL
    ref = model_source.package_ref(model)
    if ref is not None:
        return model_source.resolve(ref)
    p = Path(model)
    if p.exists() or p.is_absolute():
        return p
    if len(p.parts) == 1 or (len(p.parts) == 2 and p.parts[0] == "models"):
        for name in (p.name, p.name + ".xml"):
            if (MODELS / name).is_file():
                return MODELS / name
    return p


def model_sha256(cfg: RobotConfig) -> str | None:
    """The sha256 of the robot's MJCF file and every file it reads (``model_files.model_digest``; None if one
    cannot be read, or the model's package is not installed): in every stage's fingerprint and provenance, so that
    a model (or a file it includes) edited in place is not taken for its former self."""
    try:
        return model_digest(model_path(cfg.model))[0]
    except BipedError:  # a package that is not installed: no file to hash
        return None


def robot_inputs(cfg: Config) -> dict:
    """The robot's MJCF, the one sha256 of the files it reads and each file's, for a result's provenance
    (``inputs``); a model of an installed package: the package and its version; the integrator and time step
    (the model's own, or sim.timestep_s overriding it)."""
    sha, files = model_digest(model_path(cfg.robot.model))
    out = {"robot_model": str(model_path(cfg.robot.model)), "robot_model_sha256": sha, "robot_model_files": files,
           **model_source.source_info(cfg.robot.model)}
    return {**out, **physics_info(cfg)}


@functools.lru_cache(maxsize=16)
def _file_option(model: str | None) -> tuple[float, str]:
    spec = mujoco.MjSpec.from_file(str(model_path(model)))
    return float(spec.option.timestep), mujoco.mjtIntegrator(spec.option.integrator).name.removeprefix("mjINT_")


def physics_info(cfg: Config) -> dict:
    """The step and integrator the walk runs with: the model's own, or sim.timestep_s (said as an override)."""
    try:
        own, integrator = _file_option(cfg.robot.model)
    except Exception:  # an unreadable model: build_model says why
        return {}
    step = own if cfg.sim.timestep_s is None else cfg.sim.timestep_s
    return {"timestep_s": step, "integrator": integrator, "model_timestep_s": own,
            "timestep_source": "the model's" if cfg.sim.timestep_s is None or step == own else "sim.timestep_s (override)"}


def sim_timestep(cfg: Config) -> float:
    """The physics step of the walk (s): sim.timestep_s, or the model's own where that is null."""
    return cfg.sim.timestep_s if cfg.sim.timestep_s is not None else _file_option(cfg.robot.model)[0]


def dump_with_model(cfg: Config) -> dict:
    """``cfg.model_dump(mode="json")`` with ``robot.model_sha256`` added: what a result's fingerprint hashes."""
    dump = cfg.model_dump(mode="json")
    dump["robot"]["model_sha256"] = model_sha256(cfg.robot)
    return dump


def _spec(cfg: RobotConfig) -> tuple[Path, mujoco.MjSpec, RobotDescription]:
    """The MJCF's spec (with ``robot.legs`` as its ``bipedcli.legs`` text, if given) and its description."""
    path = model_path(cfg.model)
    model_files(path)  # the MJCF and every file it reads: regular files (checked before MuJoCo opens one)
    with held_warnings() as warned:  # a model refused: one line (MuJoCo's warning in it)
        try:
            spec = mujoco.MjSpec.from_file(str(path))
            for name, data in ((LEGS_TEXT, cfg.legs), (SIGNS_TEXT, format_frames(cfg.signs)),
                               (ZEROS_TEXT, format_frames(cfg.zeros))):
                if data is not None:  # the config's replaces the model's
                    for t in [t for t in spec.texts if t.name == name]:
                        spec.delete(t)
                    spec.add_text(name=name, data=data)
            too_large = check_size(spec)
            if too_large:
                raise BipedError(too_large)
            compiled = spec.compile()
            desc = describe(compiled)
            problem = check_joints(compiled, desc) or check_finite(compiled)
            if problem:
                raise BipedError(problem)
            add_foot_sensors(spec, desc.feet)  # a foot that is a geom only: its site and touch sensor (robot/feet.py)
        except BipedError as exc:
            raise BipedError(f"robot model {path}: {exc}{said(warned)}") from None
        except Exception as exc:  # mujoco raises a bare ValueError with the parser message
            raise BipedError(f"robot model {path} cannot be read: {one_line(str(exc))}{said(warned)}") from None
    for w in warned:
        _MUJOCO_LOG.warning("MuJoCo: %s", w)
    return path, spec, desc


@functools.lru_cache(maxsize=8)
def _describe_file(model: str | None, legs: str | None) -> RobotDescription:
    return _spec(RobotConfig(model=model, legs=legs))[2]


def describe_config(cfg: RobotConfig) -> RobotDescription:
    """The description of the configured robot (``robot.model``, ``robot.legs``) without building it."""
    return _describe_file(cfg.model, cfg.legs)


def one_line(message: str) -> str:
    """MuJoCo's message (the parser's spans lines: "XML parse error 8:\nError=... Line number=1") on one line."""
    return " ".join(part.strip() for part in message.splitlines() if part.strip()) or "(no message)"


def root_hint(spec: mujoco.MjSpec, desc: RobotDescription, name: str) -> str:
    """Why a root joint is missing, for the message: the model's own root (a free joint: a 3-D root; none at all)."""
    if name not in desc.root:
        return ""
    what = ("x", "z", "pitch")[desc.root.index(name)]
    free = [j.name or "(unnamed)" for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_FREE]
    own = (f"its root is the free joint '{free[0]}', not planar" if free
           else "it has no slide joints for the root" if not any(j.type == mujoco.mjtJoint.mjJNT_SLIDE for j in spec.joints)
           else "name its root joints")
    return (f" (the root's {what}): {own}; the controller needs a planar root, a slide x, a slide z and a hinge "
            f"pitch joint (the defaults {', '.join(ROOT_JOINTS)}, or <text name=\"{ROOT_TEXT}\" data=\"x=J z=J pitch=J\"/>)")


def build_model(cfg: RobotConfig, timestep: float | None = 0.001, pd: PDConfig | None = None,
                terrain: TerrainConfig | None = None) -> mujoco.MjModel:
    """The MJCF with the config's robot parameters and, given ``terrain`` (not flat or not the default
    surface), the ground of ``bipedcli.robot.terrain`` (flat ground with the default surface: the file's floor).

    The joints, feet and boom are the model's description (``robot.description``; ``robot.legs``
    replaces the model's ``bipedcli.legs`` text). ``timestep`` None: the model's own. The legs' actuators: a
    servo's gains are pd.* (ctrl = (kp y + kd dy/dt) / gear), a torque motor is left as the model has it (the
    controller computes the PD, ``robot/actuation.py``)."""
    path, spec, desc = _spec(cfg)
    if timestep is not None:
        spec.option.timestep = timestep
    names = {j.name for j in spec.joints}
    missing = [n for n in desc.qpos_names if n not in names]
    if missing:
        raise BipedError(f"robot model {path} has no joint '{missing[0]}'{root_hint(spec, desc, missing[0])}")
    if cfg.root == "boom":
        _apply_boom(spec, cfg, desc)
    kp, kd = desc.gains(pd or PDConfig())
    for i, jname in enumerate(desc.joint_names):
        act = spec_actuator(spec, jname)
        if act is None or act.biastype != mujoco.mjtBias.mjBIAS_AFFINE:  # none (missing_parts says so) or a motor
            continue
        g = cfg.knee_gear if desc.kinds[i] == "knee" else 1.0
        act.gear[0] = g
        act.gainprm[0] = 1.0
        act.biasprm[:3] = (0.0, -kp[i] / g**2, -kd[i] / g**2)
        act.forcerange[:] = (-cfg.motor_torque_limit_nm, cfg.motor_torque_limit_nm)
    if cfg.foot_radius_m is not None:
        set_foot_radius(spec, desc, cfg.foot_radius_m)
    feet = [spec.geom(f) for f in desc.feet if spec.geom(f) is not None]
    ground = [g for g in spec.worldbody.geoms  # the ground, by any name: world geoms the feet collide with
              if any(g.contype & f.conaffinity or g.conaffinity & f.contype for f in feet)]
    for g in feet + ground:
        if cfg.foot_friction is not None:
            g.friction[0] = cfg.foot_friction
        if cfg.contact_timeconst_s is not None:
            g.solref[:] = (cfg.contact_timeconst_s, 1.0)
        set_contact_dmin(g, cfg)
    if terrain is not None and (terrain.kind != "flat" or terrain.surface != "default"):
        from bipedcli.robot import terrain as ground

        if "floor" not in {g.name for g in spec.geoms}:
            raise BipedError(f"robot model {path} has no geom 'floor' (the terrain is built around it)")
        ground.build(spec, terrain, cfg)  # the ground's geoms, with the surface's friction and softness
        friction, timeconst = ground.surface_of(terrain, cfg)
        for g in spec.geoms:
            if g.name in desc.feet:
                g.friction[0] = friction
                g.solref[:] = (timeconst, 1.0)
    model = spec.compile()
    missing = missing_parts(model, desc)
    if missing:
        raise BipedError(f"robot model {path} lacks what the controller needs: {', '.join(missing)}")
    return model


def set_foot_radius(spec: mujoco.MjSpec, desc: RobotDescription, radius: float) -> None:
    """robot.foot_radius_m: each sphere foot's radius, its centre moved along the body's z so that its lowest point
    (at zero joint angles) stays where it was; the foot's site (the touch sensor's volume) follows the centre, a
    little larger than the sphere. A foot that is not a sphere is refused."""
    sites = {s.name: s for s in spec.sites}
    for g in spec.geoms:
        if g.name not in desc.feet:
            continue
        if g.type != mujoco.mjtGeom.mjGEOM_SPHERE:
            raise BipedError(f"robot.foot_radius_m: foot '{g.name}' is not a sphere")
        low = g.pos[2] - g.size[0]
        g.pos[2] = low + radius
        g.size[0] = radius
        site = sites.get(g.name)
        if site is not None:
            site.pos[:] = g.pos
            site.size[0] = radius + 0.002


@functools.lru_cache(maxsize=16)
def _weight(robot_json: str) -> float:
    model = build_model(RobotConfig.model_validate_json(robot_json), None)
    return float(model.body_subtreemass[0] * -model.opt.gravity[2])


def robot_weight_n(cfg: RobotConfig) -> float:
    """The robot's weight (N; the world body's subtree mass, boom armature being weightless): the push sweep's
    forces in body weights."""
    return _weight(cfg.model_dump_json())


def set_contact_dmin(geom, cfg: RobotConfig) -> None:
    """robot.contact_dmin into a contact geom's solimp (dmin, at zero penetration); null keeps the model's."""
    if cfg.contact_dmin is not None:
        geom.solimp[0] = cfg.contact_dmin


def _apply_boom(spec: mujoco.MjSpec, cfg: RobotConfig, desc) -> None:
    """The boom (robot.boom) and the torso's mass distribution (robot.torso) into the spec.

    pitch free: rooty carries only the bearing (frictionloss, damping); spring: plus the pitch spring-damper to the
    world; locked: an equality constraint holds rooty at 0. The boom's effective masses are armature added on the
    slides (inertia without weight). The torso's inertial: mass from the MJCF, centre of mass and pitch inertia from the config.
    """
    b, t = cfg.boom, cfg.torso
    x_name, z_name, pitch_name = desc.root  # the boom's joints (the description's root)
    pitch = spec.joint(pitch_name)
    spring = b.pitch == "spring"
    pitch.stiffness[0] = b.pitch_stiffness if spring else 0.0
    pitch.springref = 0.0
    pitch.damping[0] = b.bearing_damping + (b.pitch_damping if spring else 0.0)
    pitch.frictionloss = b.bearing_friction_nm
    spec.joint(x_name).armature += b.mass_x_kg  # added to the MJCF's own (the default class's 0.0005)
    spec.joint(z_name).armature += b.mass_z_kg
    if b.pitch == "locked":
        spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=pitch_name, name="boom_pitch_lock",
                          data=[0.0] * 12)  # the pitch held at 0 (polycoef 0)
    torso = spec.body(desc.torso)
    torso.ipos = [t.com_x_m, 0.0, t.com_z_m]
    torso.inertia = [t.inertia_kgm2, t.inertia_kgm2, 0.5 * t.inertia_kgm2]
    torso.explicitinertial = True


class Biped:
    """MjModel + MjData with the biped's named quantities (cf. dm_control's walker Physics).

    Index constants, from the names in the MJCF (never from declaration order):
    ``qpos_x``, ``qpos_z``, ``qpos_pitch`` (the boom), ``joint_qpos`` / ``joint_qvel`` /
    ``actuator_ids`` (the description's joint order, leg by leg), ``touch_adr``
    and ``foot_site`` (left, right), ``torso_body``.
    """

    def __init__(self, model: mujoco.MjModel):
        try:
            desc = describe(model)
        except BipedError as exc:
            raise BipedError(f"robot model: {exc}") from None
        missing = missing_parts(model, desc)
        if missing:
            raise BipedError(f"robot model lacks what the controller needs: {', '.join(missing)}")
        self.desc = desc
        self.model = model
        self.data = mujoco.MjData(model)
        m = model
        jid = [m.joint(n).id for n in desc.qpos_names]
        self.qpos_adr = np.array([m.jnt_qposadr[j] for j in jid])
        self.qvel_adr = np.array([m.jnt_dofadr[j] for j in jid])
        self.qpos_x, self.qpos_z, self.qpos_pitch = (int(a) for a in self.qpos_adr[:3])
        self.qvel_x, self.qvel_z, self.qvel_pitch = (int(a) for a in self.qvel_adr[:3])
        self.joint_qpos = [int(a) for a in self.qpos_adr[3:]]
        self.joint_qvel = [int(a) for a in self.qvel_adr[3:]]
        # the legs' actuators: MuJoCo servos or torque motors, the joints' signs and zeros (robot/actuation.py)
        try:
            self.act = Actuation.of(m, desc)
        except BipedError as exc:
            raise BipedError(f"robot model: {exc}".replace("robot model: robot model", "robot model")) from None
        self.actuator_ids = list(self.act.actuator_ids)
        self.motor = self.act.motor
        self.zero_root_z = float(m.qpos0[self.qpos_z])  # a slide's ref (Walker2d's rootz: 1.25)
        if self.motor:  # the controller computes the PD (gains from the config, WalkSimulation)
            self.gear = np.array(self.act.scale)
            self.torque_limit = np.array(self.act.torque_limit)
            self.ctrl_kp = self.ctrl_kd = self.joint_kp = self.joint_kd = None
        else:
            self.gear = np.array([m.actuator_gear[i, 0] for i in self.actuator_ids])
            self.torque_limit = np.array([m.actuator_forcerange[i, 1] for i in self.actuator_ids]) * self.gear
            # ctrl = (kp y + kd dy/dt) / g: the servo's gains seen from the controller
            self.ctrl_kp = -m.actuator_biasprm[self.actuator_ids, 1] * self.gear
            self.ctrl_kd = -m.actuator_biasprm[self.actuator_ids, 2] * self.gear
            # the PD gains at the joint, tau = kp (y - q) + kd (dy/dt - dq/dt): set from pd.* by build_model
            self.joint_kp = self.ctrl_kp * self.gear
            self.joint_kd = self.ctrl_kd * self.gear
        self.touch_adr = [int(m.sensor_adr[m.sensor(n).id]) for n in desc.feet]
        self.foot_site = [m.site(n).id for n in desc.feet]
        self.torso_body = m.body(desc.torso).id
        self.link_bodies = [m.body(n).id for n in desc.link_bodies(m)]

    # ---- named accessors
    @property
    def joint_angles(self) -> np.ndarray:
        """The joints' angles in the description's order (rad)."""
        return self.data.qpos[self.joint_qpos].copy()

    @property
    def torso_pose(self) -> np.ndarray:
        """x (m), z (m), pitch (rad, positive = forward lean)."""
        return self.data.qpos[[self.qpos_x, self.qpos_z, self.qpos_pitch]].copy()

    def foot_positions(self) -> np.ndarray:
        return self.data.site_xpos[self.foot_site][:, [0, 2]].copy()

    def touch_forces(self) -> np.ndarray:
        """Normal force on the left and right foot (N)."""
        return self.data.sensordata[self.touch_adr].copy()

    def set_posture(self, *angles: float, pitch: float = 0.0) -> None:
        """Place the robot at rest in this posture (one angle per joint, the description's order, the paper's
        convention: robot/actuation.py) with its lowest foot on the ground."""
        d = self.data
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        d.qpos[self.qpos_pitch] = pitch
        identity = all(s == 1.0 for s in self.act.sign) and all(z == 0.0 for z in self.act.zero)
        d.qpos[self.joint_qpos] = angles if identity else self.act.to_model(angles)
        mujoco.mj_kinematics(self.model, d)
        d.qpos[self.qpos_z] = -min(self.sole_heights())
        mujoco.mj_forward(self.model, d)

    def sole_heights(self) -> list[float]:
        """The lowest point of each foot's geom (m; a sphere's, a capsule's or a box's), from the last kinematics."""
        m, d = self.model, self.data
        out = []
        for foot, site in zip(self.desc.feet, self.foot_site):
            g = m.geom(foot).id
            size, t = m.geom_size[g], m.geom_type[g]
            if t == mujoco.mjtGeom.mjGEOM_SPHERE:  # the 5-link's rounded soles (site and sphere at one point)
                out.append(d.site_xpos[site, 2] - size[0])
                continue
            zaxis = np.abs(d.geom_xmat[g].reshape(3, 3)[2])  # |world z| of the geom's local axes
            if t == mujoco.mjtGeom.mjGEOM_CAPSULE:
                out.append(d.geom_xpos[g, 2] - zaxis[2] * size[1] - size[0])
            elif t == mujoco.mjtGeom.mjGEOM_BOX:
                out.append(d.geom_xpos[g, 2] - float(zaxis @ size))
            else:
                out.append(d.geom_xpos[g, 2] - m.geom_rbound[g])
        return out


def skeleton_points(desc: RobotDescription) -> list[str]:
    """The skeleton's points: the torso top, the hip, then each leg's joints below the hip and its foot."""
    out = ["torso_top", "hip"]
    for leg in desc.legs:
        out += [f"{j.kind}_{leg.name.lower()}" for j in leg.joints[1:]] + [f"foot_{leg.name.lower()}"]
    return out


def skeleton_chains(desc: RobotDescription) -> list[list[int]]:
    """Each leg's points in ``skeleton``'s rows, from the hip (point 1) down to the foot (its last)."""
    chains, k = [], 2
    for leg in desc.legs:
        n = len(leg.joints)
        chains.append([1] + list(range(k, k + n)))
        k += n
    return chains


SOLE_TYPES = tuple(int(t) for t in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_BOX))


def soles(model: mujoco.MjModel) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """The feet with a sole (a capsule, cylinder or box foot geom; not a sphere's point foot), leg by leg:
    (geom id, heel, toe) with heel and toe in the geom's frame: the ends of its axis (a capsule's or
    cylinder's z, a box's longest), the heel the one behind in its body's frame (smaller x)."""
    out = []
    for foot in describe(model).feet:
        g = model.geom(foot).id
        t = int(model.geom_type[g])
        if t not in SOLE_TYPES:
            continue
        size = model.geom_size[g]
        box = t == int(mujoco.mjtGeom.mjGEOM_BOX)
        axis = int(np.argmax(size)) if box else 2
        end = np.zeros(3)
        end[axis] = size[axis] if box else size[1]
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, model.geom_quat[g])
        forward = rot.reshape(3, 3)[0] @ end  # the end's x in the body frame
        heel, toe = (-end, end) if forward >= 0 else (end, -end)
        out.append((g, heel, toe))
    return out


def skeleton_links(model: mujoco.MjModel) -> list[tuple[str, int, int, int]]:
    """The links as (body name, geom drawn, index of the start and end point in ``skeleton``'s rows): the
    torso from the hip to its top, then each leg's bodies down the leg; the geom is the body's first capsule;
    then each sole (:func:`soles`: "<foot geom> sole", from its heel to its toe, the points after the legs')."""
    desc = describe(model)
    bodies = iter(desc.link_bodies(model)[1:])  # the joints' bodies, leg by leg: one per link of a chain
    out = [(desc.torso, 1, 0)]
    out += [(next(bodies), c[j], c[j + 1]) for c in skeleton_chains(desc) for j in range(len(c) - 1)]
    links = []
    for body, a, b in out:
        bid = model.body(body).id
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == bid]
        caps = [g for g in geoms if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE] or geoms
        links.append((body, caps[0] if caps else -1, a, b))
    k = 2 + sum(len(leg.joints) for leg in desc.legs)
    for i, (g, _, _) in enumerate(soles(model)):
        links.append((f"{model.geom(g).name} sole", g, k + 2 * i, k + 2 * i + 1))
    return links


def skeleton(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """World positions (n, k, 3) of ``skeleton_points`` for each row of qpos (n, 3 + joints), then the heel
    and toe of each sole (:func:`soles`; none for point feet).

    A row holds the description's ``qpos_names`` (the boom's x, z, pitch and the joints; placed by name).
    """
    desc = describe(model)
    d = mujoco.MjData(model)
    adr = [model.jnt_qposadr[model.joint(n).id] for n in desc.qpos_names]
    torso = model.body(desc.torso).id
    chain = []  # per point after the hip: ("body", id) for a joint's body, ("site", id) for a foot
    for leg in desc.legs:
        chain += [(0, int(model.jnt_bodyid[model.joint(j.name).id])) for j in leg.joints[1:]]
        chain.append((1, model.site(leg.foot).id))
    # the hip: where the first leg body hangs from the torso (the 5-link's: the torso's origin; Walker2d's: 0.2 m
    # below its torso's centre), in the sagittal plane; the torso's top: its capsules' upper end (at least 0.1 m)
    first = int(model.jnt_bodyid[model.joint(desc.joint_names[0]).id])
    hip_at = model.body_pos[first] * np.array([1.0, 0.0, 1.0]) if model.body_parentid[first] == torso else np.zeros(3)
    caps = [g for g in range(model.ngeom) if model.geom_bodyid[g] == torso
            and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE]
    top = np.array([0.0, 0.0, max([0.1] + [float(model.geom_pos[g][2] + model.geom_size[g][1]) for g in caps])])
    sole = soles(model)
    out = np.empty((qpos.shape[0], 2 + len(chain) + 2 * len(sole), 3))
    for i, q in enumerate(qpos):
        d.qpos[adr] = q
        mujoco.mj_kinematics(model, d)
        rot = d.xmat[torso].reshape(3, 3)
        out[i, 0] = d.xpos[torso] + rot @ top
        out[i, 1] = d.xpos[torso] + rot @ hip_at
        for k, (site, idx) in enumerate(chain):
            out[i, 2 + k] = d.site_xpos[idx] if site else d.xpos[idx]
        for k, (g, heel, toe) in enumerate(sole):
            rot = d.geom_xmat[g].reshape(3, 3)
            out[i, 2 + len(chain) + 2 * k] = d.geom_xpos[g] + rot @ heel
            out[i, 3 + len(chain) + 2 * k] = d.geom_xpos[g] + rot @ toe
    return out
