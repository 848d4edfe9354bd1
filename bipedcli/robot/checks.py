"""What a robot model must be beyond what MuJoCo's compiler checks, said in one line before anything runs.

- Its size (:func:`check_size`, on the parsed spec, before it is compiled): a model of tens of thousands of
  bodies or geoms overflows MuJoCo's stack in the first step (``mj_stackAlloc: out of memory``).
- Its masses and inertias finite (:func:`check_finite`): the compiler refuses negative ones, but takes ``inf``,
  with which the walk "diverges" at once.
- Its joints what the description says they are (:func:`check_joints`): a hip, knee or ankle is a hinge (the
  DMPs' angles are radians: a slide would be driven in metres); the boom's root is slide x, slide z and a hinge
  pitch (one free joint named for all three is no planar root); no joint or foot named twice (in both legs,
  or a leg's joint that is also a root joint).
"""

from __future__ import annotations

import contextlib
import threading

import mujoco
import numpy as np

#: the most bodies and geoms a robot model may have (the bundled ones: 6 and 8 bodies, 8 geoms each; the terrain's
#: geoms are added after this check). A 1 s walk of 10,000 static geoms took 94 s, of 1,000 colliding bodies 32 s
MAX_BODIES = 100
MAX_GEOMS = 1000

_TYPES = {int(mujoco.mjtJoint.mjJNT_FREE): "free", int(mujoco.mjtJoint.mjJNT_BALL): "ball",
          int(mujoco.mjtJoint.mjJNT_SLIDE): "slide", int(mujoco.mjtJoint.mjJNT_HINGE): "hinge"}
#: arrays of the compiled model that must be finite (the masses and inertias named as such)
_FINITE = ("body_mass", "body_inertia", "body_pos", "body_ipos", "geom_size", "geom_pos", "geom_friction",
           "jnt_range", "jnt_stiffness", "dof_damping", "dof_armature", "dof_frictionloss")


def check_size(spec: mujoco.MjSpec) -> str | None:
    """Why the parsed model is too large to simulate, or None."""
    nb, ng = len(spec.bodies), len(spec.geoms)
    if nb > MAX_BODIES:
        return f"{nb:,} bodies; at most {MAX_BODIES:,} are simulated"
    if ng > MAX_GEOMS:
        return f"{ng:,} geoms; at most {MAX_GEOMS:,} are simulated"
    return None


def check_finite(model: mujoco.MjModel) -> str | None:
    """The first non-finite mass, inertia or other physical value of the compiled model, or None."""
    for field in _FINITE:
        values = np.asarray(getattr(model, field))
        if values.size == 0:  # a model without joints (or geoms): nothing to check here
            continue
        bad = np.argwhere(~np.isfinite(values.reshape(len(values), -1)))
        if len(bad):
            i = int(bad[0][0])
            obj, what = field.split("_", 1)
            kind = {"body": mujoco.mjtObj.mjOBJ_BODY, "geom": mujoco.mjtObj.mjOBJ_GEOM,
                    "jnt": mujoco.mjtObj.mjOBJ_JOINT, "dof": None}[obj]
            name = mujoco.mj_id2name(model, kind, i) if kind is not None else None
            owner = {"body": "body", "geom": "geom", "jnt": "joint", "dof": "degree of freedom"}[obj]
            label = f"{owner} '{name}'" if name else f"{owner} {i}"
            return f"{label} has a non-finite {what} ({values.reshape(len(values), -1)[tuple(bad[0])]:g})"
    return None


def _type(model: mujoco.MjModel, name: str) -> str | None:
    j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    return None if j < 0 else _TYPES.get(int(model.jnt_type[j]), "unknown")


def check_joints(model: mujoco.MjModel, desc) -> str | None:
    """Why the description's joints and feet do not fit the controller, or None (joints the model lacks are
    left to ``description.missing_parts``)."""
    for name, axis, want in zip(desc.root, ("x", "z", "pitch"), ("slide", "slide", "hinge")):
        got = _type(model, name)
        if got == "free":
            return (f"the root's {axis} is the free joint '{name}'; a free joint is not a planar root: "
                    f"bipedcli.root needs a slide x, a slide z and a hinge pitch joint")
        if got is not None and got != want:
            return f"the root's {axis} joint '{name}' is a {got} joint; it must be a {want}"
    seen: dict[str, str] = {}
    roles = [(name, f"the root's {axis}") for name, axis in zip(desc.root, ("x", "z", "pitch"))]
    roles += [(j.name, f"leg {j.leg}'s {j.kind}") for j in desc.joints]
    for name, role in roles:
        if name in seen:
            return f"joint '{name}' is named as {seen[name]} and as {role}; each joint has one role"
        seen[name] = role
    feet = list(desc.feet)
    for i, foot in enumerate(feet):
        if foot in feet[:i]:
            return f"foot '{foot}' is named for two legs; each leg has its own foot"
    for j in desc.joints:
        got = _type(model, j.name)
        if got is not None and got != "hinge":
            return (f"the {j.kind} joint '{j.name}' is a {got} joint; a {j.kind} must be a hinge (its "
                    f"primitive is an angle in radians)")
    return None


# --------------------------------------------------------------------------- MuJoCo's warnings while a model is read
_HELD = threading.local()


@contextlib.contextmanager
def held_warnings():
    """Within (this thread): MuJoCo's warnings are kept in the list yielded instead of printed, so that a model
    refused is one line (the warning, if any, said in it) and one accepted can print them after."""
    prev = getattr(_HELD, "warnings", None)
    _HELD.warnings = []
    try:
        yield _HELD.warnings
    finally:
        _HELD.warnings = prev


def hold(message: str) -> bool:
    """Keep MuJoCo's warning ``message`` if :func:`held_warnings` is active in this thread (True), else False."""
    held = getattr(_HELD, "warnings", None)
    if held is None:
        return False
    held.append(message.strip())
    return True


def said(warnings: list[str]) -> str:
    """The first held warning as the end of a one-line refusal ("" without one)."""
    return f" (MuJoCo warned: {warnings[0].splitlines()[0]})" if warnings else ""
