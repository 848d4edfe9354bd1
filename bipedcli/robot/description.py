"""The robot's description: legs, their joints by kind, feet, the boom, derived once from the compiled MJCF.

Everything above this module (the controller's joint count and coupling, the first step's postures,
the loop's log columns, the tables, the figures, the analyses' state vector) reads the joints from
here instead of naming them. The mapping of joint names to legs and kinds comes from the model:

* a custom text ``bipedcli.legs`` in the MJCF (or the config's ``robot.legs``, which replaces it)::

      <custom><text name="bipedcli.legs" data="L: hip=HIP_JOINT knee=KNEE_JOINT foot=FOOT; R: ..."/></custom>

  one ``;``-separated entry per leg (left first), its joints ``kind=joint`` from the torso down
  (each joint's actuator has the joint's name; kinds: hip, knee, ankle) and ``foot=NAME``: the foot's touch sensor, site and
  geom (one name for the three);
* without it, a naming convention: legs L and R, joints ``<kind>_<l|r>`` for each known kind the
  model has, feet ``foot_<l|r>``.

The root joints (the boom: slide x, slide z, pitch) and the torso body come from the custom text
``bipedcli.root`` (``x=J z=J pitch=J torso=BODY``), else the defaults ``ROOT_JOINTS`` / ``TORSO``.
A joint's label is its leg and kind, ``f"{leg}_{kind.upper()}"``: the log columns ``q_<label>``, ...
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from bipedcli.core.oscillators import coupling_matrix
from bipedcli.robot.actuation import joint_actuator
from bipedcli.infra.errors import BipedError

LEGS_TEXT = "bipedcli.legs"
ROOT_TEXT = "bipedcli.root"
ROOT_JOINTS = ("rootx", "rootz", "rooty")  # the boom: torso x, z and pitch (defaults)
TORSO = "torso"
LEG_NAMES = ("L", "R")  # the naming convention's legs (left first); the right leg's oscillators run pi behind
KINDS = ("hip", "knee", "ankle")  # joint kinds the controller knows (gains pd.kp_<kind>, offsets, weights by kind)
PAPER_KINDS = ("hip", "knee")  # the 5-link biped's (the convention's when a model has none of the kinds)
NLEG = 2


@dataclass(frozen=True)
class Joint:
    name: str  # the MJCF joint, and its actuator
    leg: str  # "L" | "R"
    kind: str  # "hip" | "knee" | "ankle"

    @property
    def label(self) -> str:
        return f"{self.leg}_{self.kind.upper()}"


@dataclass(frozen=True)
class Leg:
    name: str
    joints: tuple[Joint, ...]  # from the torso down
    foot: str  # touch sensor, site and geom


@dataclass(frozen=True)
class RobotDescription:
    legs: tuple[Leg, ...]
    root: tuple[str, str, str] = ROOT_JOINTS
    torso: str = TORSO

    # ---- the joints in the CPG's order (leg by leg, each from the torso down)
    @functools.cached_property
    def joints(self) -> tuple[Joint, ...]:
        return tuple(j for leg in self.legs for j in leg.joints)

    @property
    def nj(self) -> int:
        return len(self.joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(j.label for j in self.joints)

    @property
    def kinds(self) -> tuple[str, ...]:
        return tuple(j.kind for j in self.joints)

    @property
    def leg_of(self) -> tuple[int, ...]:
        """Each joint's leg index (0 left, 1 right)."""
        return tuple(i for i, leg in enumerate(self.legs) for _ in leg.joints)

    @property
    def feet(self) -> tuple[str, ...]:
        return tuple(leg.foot for leg in self.legs)

    @property
    def coupling(self) -> np.ndarray:
        """Eq 11 generalised: +1 for two joints of one leg, -1 for joints of different legs, 0 on the diagonal."""
        return coupling_matrix(self.leg_of)

    @property
    def offsets(self) -> np.ndarray:
        """Each limb oscillator's phase relative to phi_ref: 0 for the left leg, pi for the right."""
        return np.array([math.pi * leg for leg in self.leg_of])

    def by_kind(self, values: dict[str, float]) -> list[float]:
        """One value per joint from a value per kind (gains, offsets y_m)."""
        missing = [k for k in dict.fromkeys(self.kinds) if k not in values]
        if missing:
            raise BipedError(f"no value for joint kind {missing[0]}")
        return [values[k] for k in self.kinds]

    def gains(self, pd) -> tuple[list[float], list[float]]:
        """kp and kd of each joint from the config's pd section (pd.kp_<kind>, pd.kd_<kind>)."""
        kinds = dict.fromkeys(self.kinds)
        return (self.by_kind({k: getattr(pd, f"kp_{k}") for k in kinds}),
                self.by_kind({k: getattr(pd, f"kd_{k}") for k in kinds}))

    # ---- the simulation's log (sim.loop): one row per logged step
    @functools.cached_property
    def log_columns(self) -> tuple[str, ...]:
        lab, legs = self.labels, [leg.name for leg in self.legs]
        return tuple(["time_s", "cpg_on", "phi_ref", "omega_ref"]
                     + [f"{p}_{j}" for p in ("phi", "des", "q", "tau") for j in lab]
                     + [f"touch_{leg}" for leg in legs] + [f"contact_{leg}" for leg in legs]
                     + ["torso_x", "torso_z", "torso_pitch", "push_n"])

    @property
    def qpos_names(self) -> tuple[str, ...]:
        """The robot's generalised positions in the order of ``walk.qpos_rows``: root x, z, pitch, the joints."""
        return (*self.root, *self.joint_names)

    def link_bodies(self, model: mujoco.MjModel) -> list[str]:
        """The torso, then each joint's body (thigh, shank, ...)."""
        return [self.torso] + [model.body(model.jnt_bodyid[model.joint(j).id]).name for j in self.joint_names]


# --------------------------------------------------------------------------- from the model
def _text(model: mujoco.MjModel, name: str) -> str | None:
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, name)
    if i < 0:
        return None
    a, n = model.text_adr[i], model.text_size[i]
    return bytes(model.text_data[a:a + n]).split(b"\0", 1)[0].decode()


def parse_legs(text: str) -> tuple[Leg, ...]:
    """``"L: hip=J knee=J foot=F; R: ..."`` -> legs (BipedError on a malformed entry)."""
    legs = []
    for entry in (e.strip() for e in text.split(";")):
        if not entry:
            continue
        name, sep, rest = entry.partition(":")
        pairs = [p.split("=", 1) for p in rest.split()]
        if not sep or not name.strip() or any(len(p) != 2 or not p[1] for p in pairs):
            raise BipedError(f"robot legs: cannot read '{entry}' (expected 'LEG: kind=joint ... foot=NAME')")
        kv = dict(pairs)
        foot = kv.pop("foot", None)
        unknown = [k for k in kv if k not in KINDS]
        if unknown or not kv or foot is None:
            what = f"unknown joint kind '{unknown[0]}' (known: {', '.join(KINDS)})" if unknown else (
                "no joints" if not kv else "no foot=NAME")
            raise BipedError(f"robot legs: leg {name.strip()}: {what}")
        legs.append(Leg(name.strip(), tuple(Joint(j, name.strip(), k) for k, j in kv.items()), foot))
    if len(legs) != NLEG:
        raise BipedError(f"robot legs: {len(legs)} leg(s) given, the controller needs {NLEG} (left, right)")
    if legs[0].joints and [j.kind for j in legs[0].joints] != [j.kind for j in legs[1].joints]:
        raise BipedError("robot legs: both legs need the same joint kinds in the same order")
    return tuple(legs)


def _convention(model: mujoco.MjModel) -> tuple[Leg, ...]:
    legs = []
    for leg in LEG_NAMES:
        s = leg.lower()
        kinds = [k for k in KINDS if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{k}_{s}") >= 0]
        legs.append(Leg(leg, tuple(Joint(f"{k}_{s}", leg, k) for k in kinds or PAPER_KINDS), f"foot_{s}"))
    return tuple(legs)


def _root(model: mujoco.MjModel) -> tuple[tuple[str, str, str], str]:
    text = _text(model, ROOT_TEXT)
    if text is None:
        return ROOT_JOINTS, TORSO
    kv = dict(p.split("=", 1) for p in text.split() if "=" in p)
    return (kv.get("x", ROOT_JOINTS[0]), kv.get("z", ROOT_JOINTS[1]), kv.get("pitch", ROOT_JOINTS[2])), \
        kv.get("torso", TORSO)


def describe(model: mujoco.MjModel) -> RobotDescription:
    """The description of a compiled model (``bipedcli.legs`` / ``bipedcli.root`` or the convention)."""
    text = _text(model, LEGS_TEXT)
    legs = parse_legs(text) if text is not None else _convention(model)
    root, torso = _root(model)
    return RobotDescription(legs, root, torso)


def missing_parts(model: mujoco.MjModel, desc: RobotDescription) -> list[str]:
    """What the loop needs from the MJCF and the model lacks: 'joint ...', 'touch sensor ...', ..."""
    O = mujoco.mjtObj
    need = [(O.mjOBJ_JOINT, "joint", n) for n in desc.qpos_names]
    need += [(O.mjOBJ_ACTUATOR, "actuator", n) for n in desc.joint_names]  # named so, or driving the joint
    for what, obj in (("touch sensor", O.mjOBJ_SENSOR), ("site", O.mjOBJ_SITE), ("geom", O.mjOBJ_GEOM)):
        need += [(obj, what, n) for n in desc.feet]
    need.append((O.mjOBJ_BODY, "body", desc.torso))
    out = []
    for obj, what, name in need:
        i = joint_actuator(model, name) if what == "actuator" else mujoco.mj_name2id(model, obj, name)
        if i < 0 or (what == "touch sensor" and model.sensor_type[i] != mujoco.mjtSensor.mjSENS_TOUCH):
            out.append(f"{what} '{name}'")
    feet = [mujoco.mj_name2id(model, O.mjOBJ_GEOM, n) for n in desc.feet]
    if all(f >= 0 for f in feet) and not all(_touches_ground(model, f) for f in feet):
        out.append("a ground geom the feet collide with (contype/conaffinity), e.g. a plane named 'floor'")
    return out


def _touches_ground(model: mujoco.MjModel, foot: int) -> bool:
    """Whether a geom outside the robot (not of the foot's top-level body's tree) can collide with geom ``foot``
    (MuJoCo's contype/conaffinity test)."""
    robot = model.body_rootid[model.geom_bodyid[foot]]
    return any(model.body_rootid[model.geom_bodyid[g]] != robot
               and (model.geom_contype[g] & model.geom_conaffinity[foot]
                    or model.geom_conaffinity[g] & model.geom_contype[foot])
               for g in range(model.ngeom))


@functools.cache
def default_description() -> RobotDescription:
    """The bundled model's (models/biped5.xml) description."""
    from bipedcli.infra.paths import MODELS

    return describe(mujoco.MjModel.from_xml_path(str(MODELS / "biped5.xml")))


def joint_labels(columns, leg: str | None = None) -> list[str]:
    """The joint labels of a timeseries table (its ``q_<label>`` columns), of one leg if given."""
    labels = [c[2:] for c in columns if c.startswith("q_")]
    return [lab for lab in labels if leg is None or lab.split("_", 1)[0] == leg]
