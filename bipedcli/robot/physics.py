"""The robot's state by name (cf. dm_control's ``Physics``): what the experiments read and write.

``Physics`` wraps one ``Biped`` (MjModel + MjData and its index constants) and gives the quantities an
experiment needs by name: the time, the torso's x, z and pitch, a joint's angle and velocity by its leg and
kind, a foot's touch force and position, and the forces applied from outside (the push on the torso, a
wrench on any body). Above ``robot/`` nothing indexes ``qpos`` / ``qvel`` / ``xfrc_applied`` with the
boom's or a joint's address: it asks this object. The loop's hot path (``sim/loop.py``, its C kernel)
reads the same addresses from ``Biped`` directly, in the same order of floating-point operations.
"""

from __future__ import annotations

import numpy as np

from bipedcli.robot.model import Biped


class Physics:
    """Named accessors on one robot's MjData. ``z0``: what is added to the root's z slide to give the torso's
    height above the floor (the model's rest height minus the slide's reference, see ``WalkSimulation``)."""

    def __init__(self, bot: Biped, z0: float = 0.0):
        self.bot = bot
        self.model, self.data = bot.model, bot.data
        self.z0 = float(z0)
        self.torso_body = bot.torso_body
        self._index = {(j.leg, j.kind): i for i, j in enumerate(bot.desc.joints)}

    # ---- time
    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return float(self.data.time)

    # ---- the torso (the boom's three coordinates)
    @property
    def torso_x(self) -> float:
        """The torso's x along the boom (m, from the start position)."""
        return float(self.data.qpos[self.bot.qpos_x])

    @property
    def torso_z(self) -> float:
        """The torso's height above the floor (m): the root's slide plus ``z0``."""
        return float(self.data.qpos[self.bot.qpos_z]) + self.z0

    @property
    def torso_pitch(self) -> float:
        """The torso's pitch (rad, positive = leaning forward)."""
        return float(self.data.qpos[self.bot.qpos_pitch])

    @property
    def torso_vx(self) -> float:
        """The torso's forward speed (m/s)."""
        return float(self.data.qvel[self.bot.qvel_x])

    # ---- joints by leg and kind (the model's coordinates; the paper's convention: robot/actuation.py)
    def joint_index(self, leg: str, kind: str) -> int:
        """The joint's index in the description's order (``leg``: "L" / "R", ``kind``: "hip", "knee", "ankle")."""
        try:
            return self._index[(leg, kind)]
        except KeyError:
            raise KeyError(f"this robot has no {kind} joint on leg {leg}") from None

    def joint_q(self, leg: str, kind: str) -> float:
        """The joint's angle (rad, the model's coordinate)."""
        return float(self.data.qpos[self.bot.joint_qpos[self.joint_index(leg, kind)]])

    def joint_qd(self, leg: str, kind: str) -> float:
        """The joint's angular velocity (rad/s, the model's coordinate)."""
        return float(self.data.qvel[self.bot.joint_qvel[self.joint_index(leg, kind)]])

    # ---- feet (0 left, 1 right)
    def foot_force(self, leg: int) -> float:
        """The foot's touch sensor: the normal contact force (N)."""
        return float(self.data.sensordata[self.bot.touch_adr[leg]])

    def foot_x(self, leg: int) -> float:
        """The foot site's x (m)."""
        return float(self.data.site_xpos[self.bot.foot_site[leg], 0])

    def foot_site_position(self, leg: int) -> np.ndarray:
        """The foot site's position (m, world x y z; a copy)."""
        return self.data.site_xpos[self.bot.foot_site[leg]].copy()

    def foot_body(self, leg: int) -> int:
        """The id of the body that carries the foot's geom (biped5's shank, biped7's foot)."""
        m = self.model
        return int(m.geom_bodyid[m.geom(self.bot.desc.legs[leg].foot).id])

    def body_com(self, body: int) -> np.ndarray:
        """The body's centre of mass (m, world; a copy)."""
        return self.data.xipos[body].copy()

    # ---- forces from outside (MjData.xfrc_applied)
    def set_torso_force(self, fx: float) -> None:
        """A horizontal force on the torso along x (N, + forward): the push."""
        self.data.xfrc_applied[self.torso_body, 0] = fx

    def apply_wrench(self, body: int, wrench) -> None:
        """Force (3) and torque (3) about the body's centre of mass, held until changed."""
        self.data.xfrc_applied[body] = wrench

    def clear_wrench(self, body: int) -> None:
        self.data.xfrc_applied[body] = 0.0

    def clear_forces(self) -> None:
        """No force from outside on any body."""
        self.data.xfrc_applied[:] = 0.0
