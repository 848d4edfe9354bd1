"""Feet and ground of a model that was not written for bipedcli: a foot given as a geom only, a floor by any name.

The loop reads each foot's normal force from a MuJoCo touch sensor and its position from a site, one name
for the touch sensor, the site and the geom (``robot/description.py``). A model whose feet are geoms
without them (Gymnasium's Walker2d, dm_control's walker) gets them at build time, in the spec, never in
its file: a site of the foot geom's own shape and pose, ``FOOT_SITE_MARGIN_M`` larger, and a touch
sensor on it. MuJoCo's touch sensor sums the normal forces of the contacts of the site's body whose
point lies in the site's volume: for a foot body whose only collision geom is the foot, that is the
normal force of the contacts between the foot geom and the ground (``contact_normal_force`` computes
the same from ``mjData.contact``; tests/test_walker2d.py compares them).

The ground is every geom of the world body that can collide with a foot (contype/conaffinity), whatever
its name (``ground_geoms``).
"""

from __future__ import annotations

import mujoco
import numpy as np

#: the added foot site is this much larger than the foot geom (m), so that every contact point of the geom
#: (within its penetration) lies inside it
FOOT_SITE_MARGIN_M = 0.01
_SITE_TYPES = {int(mujoco.mjtGeom.mjGEOM_SPHERE), int(mujoco.mjtGeom.mjGEOM_CAPSULE),
               int(mujoco.mjtGeom.mjGEOM_CYLINDER), int(mujoco.mjtGeom.mjGEOM_BOX),
               int(mujoco.mjtGeom.mjGEOM_ELLIPSOID)}


def add_foot_sensors(spec: mujoco.MjSpec, feet) -> list[str]:
    """A site and a touch sensor named as each foot geom that lacks them (the spec, compiled once to read the
    geoms' resolved poses). Returns the feet given them."""
    sensors = {s.name for s in spec.sensors}
    todo = [f for f in feet if f not in sensors and spec.geom(f) is not None]
    if not todo:
        return []
    model = spec.compile()
    sites = {s.name for s in spec.sites}
    for foot in todo:
        g = model.geom(foot).id
        gtype = int(model.geom_type[g])
        if foot not in sites:
            size = model.geom_size[g].copy()
            if gtype not in _SITE_TYPES:  # a mesh or plane foot: its bounding sphere
                gtype, size = int(mujoco.mjtGeom.mjGEOM_SPHERE), np.array([model.geom_rbound[g], 0.0, 0.0])
            n = {int(mujoco.mjtGeom.mjGEOM_SPHERE): 1, int(mujoco.mjtGeom.mjGEOM_CAPSULE): 1,
                 int(mujoco.mjtGeom.mjGEOM_CYLINDER): 1}.get(gtype, 3)
            size[:n] += FOOT_SITE_MARGIN_M
            spec.geom(foot).parent.add_site(name=foot, type=mujoco.mjtGeom(gtype), size=size.tolist(),
                                            pos=model.geom_pos[g].tolist(), quat=model.geom_quat[g].tolist(),
                                            group=5)
        spec.add_sensor(name=foot, type=mujoco.mjtSensor.mjSENS_TOUCH, objtype=mujoco.mjtObj.mjOBJ_SITE,
                        objname=foot)
    return todo


def _collide(model: mujoco.MjModel, a: int, b: int) -> bool:
    return bool(model.geom_contype[a] & model.geom_conaffinity[b] or model.geom_conaffinity[a] & model.geom_contype[b])


def ground_geoms(model: mujoco.MjModel, feet) -> list[int]:
    """The world body's geoms that can collide with any of the feet (the ground, by any name)."""
    ids = [model.geom(f).id for f in feet]
    return [g for g in range(model.ngeom) if model.geom_bodyid[g] == 0 and any(_collide(model, g, f) for f in ids)]


def contact_normal_force(model: mujoco.MjModel, data: mujoco.MjData, foot: str) -> float:
    """The normal force (N) of the contacts between the foot geom and the ground, from mjData.contact."""
    f = model.geom(foot).id
    ground = set(ground_geoms(model, [foot]))
    out, wrench = 0.0, np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        if (c.geom1 == f and c.geom2 in ground) or (c.geom2 == f and c.geom1 in ground):
            mujoco.mj_contactForce(model, data, i, wrench)
            out += wrench[0]
    return out
