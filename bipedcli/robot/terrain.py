"""The ground ahead of the robot (config section ``terrain``): flat, seesaw, slope, step or rough,
built into the MJCF, and the surface's friction and contact softness.

x = 0 is the torso's start; heights are from the start's floor, positive up. The robot is
planar, so the ground only varies along x: a piecewise-linear height profile (``Terrain.xs``,
``Terrain.zs``) gives the static ground under the robot, and each of its segments above the
lowest level becomes a box whose top face is that segment (a step is two points at one x: the
higher box's side is the riser). The floor plane ("floor") moves down to the lowest level. The
seesaw is a body of its own: a steel plate on a hinge about the lateral axis at the top of a
pivot (7 mm, at the plate's centre), lying with its near end on the floor at the start; its
profile (the plate level at its top, 9 mm) serves the fall check only.

The fall check judges the torso's height above the ground under it (``height_at``): the C
kernel (``_cpgloop.c``, ``ground_at``) reads the same profile with the same operations.

Surfaces (``SURFACES``): the paper's experiment walked over carpet, a cork sheet (3 mm) and a
metal plate without giving friction or stiffness; the presets are indicative estimates. The
contact of a foot with the ground takes the larger friction of the two geoms and the mean of
their solref, so a surface sets both the feet and the ground.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import asdict, dataclass, field

import mujoco
import numpy as np

from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import Config, TerrainConfig
from bipedcli.settings.robot_section import RobotConfig

FAR_M = 50.0  # the floor plane's half length (models/biped5.xml): the profile runs over [-FAR_M, FAR_M]
ROUGH_DX_M = 0.01  # the rough profile's grid
#: a feature is crossed when the robot has walked CROSS_STEPS heel strikes (both feet) landing more than
#: CROSS_MARGIN_M beyond its end (a step: its edge): walking on past it, not a stumble over it
CROSS_MARGIN_M, CROSS_STEPS = 0.05, 4
BOX_DEPTH_M = 0.05  # terrain boxes reach this far below the lowest level
SEESAW_BODY = "seesaw"


@dataclass(frozen=True)
class Surface:
    friction: float  # sliding friction coefficient (MuJoCo's friction[0]) of feet and ground
    timeconst_s: float  # MuJoCo solref time constant (damping ratio 1): larger = softer
    source: str


#: name -> Surface; "default" uses robot.foot_friction and robot.contact_timeconst_s
SURFACES: dict[str, Surface] = {
    "carpet": Surface(0.6, 0.012, "friction: shoe-sole rubber on dry carpet, about 0.5-0.7 in floor slip-resistance "
                      "tables (our mid value); softness: a pile that gives a few mm under the 2 kg robot (time "
                      "constant 3 x the default's 4 ms): our estimate"),
    "cork": Surface(0.8, 0.008, "friction: cork is a high-friction surface, about 0.7-0.9 against rubber (our "
                    "estimate); softness: a 3 mm cork sheet (the paper's thickness) over a hard floor, between "
                    "carpet and metal (2 x the default's time constant): our estimate"),
    "metal": Surface(0.35, 0.002, "friction: plastic on dry steel, static 0.20-0.45 (Lust CDA3000 Engineering "
                     "Guide, table 7.21, 'coefficients of friction of various material pairings'); softness: hard, "
                     "MuJoCo's stiffest advised time constant, twice the 1 ms step"),
}


def surface_of(terrain: TerrainConfig, robot: RobotConfig) -> tuple[float, float]:
    """(friction, solref time constant) of the feet and the ground."""
    if terrain.surface == "default":
        if robot.foot_friction is None or robot.contact_timeconst_s is None:
            raise BipedError("terrain.surface default takes robot.foot_friction and robot.contact_timeconst_s, which "
                             "are null (the model's own contact): give them, or another terrain.surface")
        return robot.foot_friction, robot.contact_timeconst_s
    s = SURFACES[terrain.surface]
    return s.friction, s.timeconst_s


def rough_profile(t: TerrainConfig) -> tuple[np.ndarray, np.ndarray]:
    """x and height of the rough stretch: white noise smoothed by a Gaussian (the heights' autocorrelation
    is exp(-d^2 / 2 l^2), l the correlation length), scaled to the RMS height, tapered (half a cosine over one correlation length) to 0 at both ends."""
    x = t.feature_x_m + np.arange(0.0, t.rough_length_m + ROUGH_DX_M / 2, ROUGH_DX_M)
    rng = np.random.default_rng(t.rough_seed)
    pad = int(math.ceil(3 * t.rough_correlation_m / ROUGH_DX_M))
    noise = rng.standard_normal(x.size + 2 * pad)
    k = np.arange(-pad, pad + 1) * ROUGH_DX_M
    kernel = np.exp(-0.5 * (k / (t.rough_correlation_m / math.sqrt(2))) ** 2)
    z = np.convolve(noise, kernel, mode="valid")[: x.size]
    s = x - x[0]
    taper = np.clip(np.minimum(s, s[-1] - s) / t.rough_correlation_m, 0.0, 1.0)
    z = z * (0.5 - 0.5 * np.cos(math.pi * taper))
    rms = float(np.sqrt(np.mean(z**2)))
    z = z * (t.rough_rms_m / rms) if rms > 0 else z * 0.0
    z[0] = z[-1] = 0.0
    return x, z


@dataclass
class Terrain:
    """The ground: ``kind``, its static height profile and where its feature lies."""

    cfg: TerrainConfig
    xs: list[float] = field(default_factory=list)  # empty: flat at 0
    zs: list[float] = field(default_factory=list)
    feature: tuple[float, float] | None = None  # (start, end) x of the feature

    @classmethod
    def of(cls, t: TerrainConfig) -> "Terrain":
        fx = t.feature_x_m
        if t.kind == "flat":
            return cls(t)
        if t.kind == "slope":
            h = t.slope_length_m * math.tan(math.radians(t.slope_deg))
            pts = [(-FAR_M, 0.0), (fx, 0.0), (fx + t.slope_length_m, h), (FAR_M, h)]
            end = fx + t.slope_length_m
        elif t.kind == "step":
            h = t.step_height_m
            pts = [(-FAR_M, 0.0), (fx, 0.0), (fx, h), (FAR_M, h)]
            end = fx
        elif t.kind == "rough":
            x, z = rough_profile(t)
            pts = [(-FAR_M, 0.0)] + list(zip(x.tolist(), z.tolist())) + [(FAR_M, 0.0)]
            end = float(x[-1])
        else:  # seesaw: the plate level at its top (the fall check's ground; the plate itself is a body)
            top = t.pivot_height_m + t.plate_thickness_m
            end = fx + t.plate_length_m
            pts = [(-FAR_M, 0.0), (fx, 0.0), (fx, top), (end, top), (end, 0.0), (FAR_M, 0.0)]
        return cls(t, [float(a) for a, _ in pts], [float(b) for _, b in pts], (fx, end))

    def height_at(self, x: float) -> float:
        """The static ground's height at x (linear between profile points; the C kernel's ground_at)."""
        xs, zs = self.xs, self.zs
        if not xs:
            return 0.0
        i = bisect.bisect_right(xs, x) - 1
        if i < 0:
            return zs[0]
        if i >= len(xs) - 1:
            return zs[-1]
        return zs[i] + (x - xs[i]) * (zs[i + 1] - zs[i]) / (xs[i + 1] - xs[i])

    @property
    def lowest(self) -> float:
        return min(self.zs) if self.zs else 0.0

    def boxes(self) -> list[tuple[tuple[float, float, float], tuple[float, float, float, float],
                                  tuple[float, float, float]]]:
        """(pos, quat wxyz, half sizes) of a box per profile segment above the lowest level (not the seesaw's)."""
        if self.cfg.kind in ("flat", "seesaw"):
            return []
        out = []
        low = self.lowest - BOX_DEPTH_M
        half_w = 1.0  # the floor plane's half width
        for (x1, z1), (x2, z2) in zip(zip(self.xs, self.zs), zip(self.xs[1:], self.zs[1:])):
            if x2 <= x1 or (z1 == z2 == self.lowest):
                continue
            theta = math.atan2(z2 - z1, x2 - x1)
            length = math.hypot(x2 - x1, z2 - z1)
            depth = 0.5 * (z1 + z2) - low
            # the top face's centre, moved down along the face's normal (-sin, cos) by half the depth
            cx = 0.5 * (x1 + x2) + math.sin(theta) * depth / 2
            cz = 0.5 * (z1 + z2) - math.cos(theta) * depth / 2
            a = -theta  # MuJoCo's rotation about +y by a takes the box's x axis to (cos a, 0, -sin a)
            out.append(((cx, 0.0, cz), (math.cos(a / 2), 0.0, math.sin(a / 2), 0.0),
                        (length / 2, half_w, depth / 2)))
        return out


def build(spec, t: TerrainConfig, robot: RobotConfig) -> None:
    """Add the terrain to an MjSpec of models/biped5.xml (whose floor geom is "floor") and set the surface."""

    friction, timeconst = surface_of(t, robot)
    terrain = Terrain.of(t)
    ground = []
    floor = spec.geom("floor")
    if terrain.lowest < 0:
        floor.pos[2] = terrain.lowest
    ground.append(floor)
    world = spec.worldbody
    for k, (pos, quat, size) in enumerate(terrain.boxes()):
        g = world.add_geom(name=f"terrain_{k}", type=mujoco.mjtGeom.mjGEOM_BOX, pos=pos, quat=quat, size=size,
                           rgba=(0.62, 0.6, 0.55, 1.0))
        g.contype = g.conaffinity = 1
        ground.append(g)
    if t.kind == "seesaw":
        half = t.plate_length_m / 2
        a = -math.asin(min(1.0, t.pivot_height_m / half))  # near end on the floor
        body = world.add_body(name=SEESAW_BODY, pos=(t.feature_x_m + half, 0.0, t.pivot_height_m),
                              quat=(math.cos(a / 2), 0.0, math.sin(a / 2), 0.0))
        body.add_joint(name=SEESAW_BODY, type=mujoco.mjtJoint.mjJNT_HINGE, axis=(0.0, 1.0, 0.0))
        plate = body.add_geom(name="seesaw_plate", type=mujoco.mjtGeom.mjGEOM_BOX,
                              pos=(0.0, 0.0, t.plate_thickness_m / 2),
                              size=(half, t.plate_width_m / 2, t.plate_thickness_m / 2),
                              density=t.plate_density_kg_m3, rgba=(0.7, 0.72, 0.75, 1.0))
        plate.contype = plate.conaffinity = 1
        ground.append(plate)
        world.add_geom(name="seesaw_pivot", type=mujoco.mjtGeom.mjGEOM_BOX,
                       pos=(t.feature_x_m + half, 0.0, t.pivot_height_m / 2),
                       size=(0.004, t.plate_width_m / 2, t.pivot_height_m / 2), rgba=(0.3, 0.3, 0.3, 1.0))
    for g in ground:
        g.friction[0] = friction
        g.solref[:] = (timeconst, 1.0)
        if robot.contact_dmin is not None:  # the feet's and the floor's impedance at first touch (robot.contact_dmin)
            g.solimp[0] = robot.contact_dmin


# --------------------------------------------------------------------------- results
def crossing_strike(strikes, feature_end_x: float):
    """The heel strike that completed the crossing of a feature ending at ``feature_end_x``: the first by which
    CROSS_STEPS strikes of both feet (``leg`` "L" and "R") have landed beyond it by CROSS_MARGIN_M; None if none."""
    beyond: list[str] = []
    for s in strikes:
        if s.x_m > feature_end_x + CROSS_MARGIN_M:
            beyond.append(s.leg)
            if set(beyond) == {"L", "R"} and len(beyond) >= CROSS_STEPS:
                return s
    return None


@dataclass
class TerrainSummary:
    """Where the robot got to relative to the terrain's feature: summary.json's terrain keys (``to_dict``).

    ``crossed_feature``: CROSS_STEPS heel strikes of both feet landed beyond the feature's end (a step: its
    edge) by CROSS_MARGIN_M; ``steps_on_feature``: heel strikes between its start and end; the feature's
    keys None on flat ground.
    """

    terrain_kind: str
    terrain_surface: str
    feature_start_x_m: float | None = None
    feature_end_x_m: float | None = None
    torso_x_past_feature_m: float | None = None
    steps_on_feature: int | None = None
    crossed_feature: bool | None = None

    @classmethod
    def of(cls, cfg: Config, strikes, torso_x: float) -> "TerrainSummary":
        """``strikes``: the walk's heel strikes (``x_m``, ``leg``); ``torso_x``: where the torso is now."""
        t = cfg.terrain
        out = cls(t.kind, t.surface)
        feature = Terrain.of(t).feature
        if feature is None:
            return out
        a, b = feature
        out.feature_start_x_m, out.feature_end_x_m, out.torso_x_past_feature_m = a, b, torso_x - b
        out.steps_on_feature = sum(1 for s in strikes if a <= s.x_m <= b)
        out.crossed_feature = crossing_strike(strikes, b) is not None
        return out

    def to_dict(self) -> dict:
        return asdict(self)
