"""Stopping (sim.stop_at_s, `biped walk --stop-at S`) as a task: the CPG brings the robot to rest standing.

The loop requests the stop at ``stop_at_s`` (``WalkSimulation.run`` ends its iterations there and goes on
with ``stop_requested`` set, in one run: the rows logged are those of an unbroken run); at the next confirmed
heel strike ``Stop.on_strike`` begins it (``CPGController.begin_stop``: eq 2 with r0 going to 0, the offsets
moved to a double support, ``stand_posture``). ``Stop.result`` tells how it went, from the logged rows
(``sim.records.StopSummary``, summary.json's stop keys).

The double support (sim.stop_posture, our assumption: the paper names walking termination as future work):

* ``last_step`` (the default): the leg that is swinging at the stop's heel strike takes a last step and ends
  ahead, the one that struck behind, hips at y_m +- sim.stop_hip_split_rad, the front knee
  sim.stop_knee_split_rad straighter than its offset and the rear one as much more flexed. The swing leg's
  step reaches further than a walking step (the hips' split) and lands before the robot has passed over its
  stance foot: it catches the forward speed (about 0.3 m/s on the free boom) with both feet on the ground.
  From that step's heel strike the hips' target narrows to +- sim.stop_stance_split_rad (the offsets move
  with r again, continuously): the feet stay where they landed, the hips stop pushing them apart.
* ``strike_ahead`` (the former stop): the leg that struck ends ahead, hips at y_m +- 0.25 rad, knees at their
  offset. On the free boom the rear (swing) foot never reaches the ground again and the robot tips over its
  front foot about 0.8 s later; on the spring boom it comes to rest.

Measured (free-boom defaults, seeds 1..10, stops at 15, 20, 25 and 33.3 s): last_step comes to rest in double
support from every one. The rest is not for ever: standing, the feet creep apart on MuJoCo's soft friction
(with ``mjModel.opt.noslip_iterations`` the stance holds still) and the torso sinks, the faster the wider the
hips' target: about 3.7 mm/s at +-0.4 rad (a fall as "torso too low" 28 s after the stop), about 1.5 mm/s at
the stance's +-0.25 (0.05 m lower 40 s after the stop). A rest is judged over the REST_WINDOW_S at the end.
"""

from __future__ import annotations

import numpy as np

from bipedcli.robot.description import default_description
from bipedcli.sim.records import StopSummary, Strike
from bipedcli.sim.task import Task

#: a stopped robot is at rest when its torso speed stays below REST_SPEED_M_S; judged over the last REST_WINDOW_S
REST_SPEED_M_S, REST_WINDOW_S = 0.02, 2.0
#: `biped walk --stop-at S` (without --duration) walks until S + STOP_SETTLE_S: rest comes about 2 s after S
STOP_SETTLE_S = 6.0


def torso_speed(log: np.ndarray, columns=None) -> np.ndarray:
    """The torso's speed (m/s, x and z) at each logged row (``columns``: the log's, default the bundled robot's)."""
    columns = list(columns or default_description().log_columns)
    t = log[:, 0]
    if t.size < 2:
        return np.zeros(t.size)
    vx = np.gradient(log[:, columns.index("torso_x")], t)
    vz = np.gradient(log[:, columns.index("torso_z")], t)
    return np.hypot(vx, vz)


def stand_posture(ctrl, sim_cfg, struck: int) -> list[float]:
    """The joint angles a stop begun at a heel strike of leg ``struck`` (0 left, 1 right) goes to
    (sim.stop_posture: see the module's docstring)."""
    if sim_cfg.stop_posture == "strike_ahead":
        return ctrl.standing_posture(struck)
    return ctrl.standing_posture(1 - struck, sim_cfg.stop_hip_split_rad, sim_cfg.stop_knee_split_rad)


def stance_posture(ctrl, sim_cfg, landed: int) -> list[float] | None:
    """last_step: the posture the offsets go to from the heel strike of its last step (leg ``landed`` ahead),
    hips +-sim.stop_stance_split_rad; None: stay (strike_ahead, or sim.stop_stance_split_rad null)."""
    if sim_cfg.stop_posture == "strike_ahead" or sim_cfg.stop_stance_split_rad is None:
        return None
    return ctrl.standing_posture(landed, sim_cfg.stop_stance_split_rad, sim_cfg.stop_knee_split_rad)


class Stop(Task):
    """The stop of one walk (the loop holds it as ``WalkSimulation.stop``: its hooks run whatever task is run)."""

    def __init__(self, stop_at_s: float):
        self.stop_at_s = stop_at_s
        self.strike: Strike | None = None  # the heel strike at which the CPG began to stop
        self.landed: Strike | None = None  # the next heel strike of the other leg: the last step's

    def before_step(self, sim):
        return None  # the loop's own: it runs inside whatever the walk runs

    def on_strike(self, sim, strike: Strike) -> None:
        """A requested stop begins at the next heel strike (its posture: ``stand_posture``); the other leg's next
        heel strike lands its last step (from there the offsets go to ``stance_posture``)."""
        leg = 0 if strike.leg == "L" else 1
        if sim.stop_requested and not sim.ctrl.stopping:
            sim.ctrl.begin_stop(stand_posture(sim.ctrl, sim.cfg.sim, leg))
            self.strike = strike
        elif self.strike is not None and self.landed is None and strike.leg != self.strike.leg:
            self.landed = strike
            stance = stance_posture(sim.ctrl, sim.cfg.sim, leg)
            if stance is not None:
                sim.ctrl.retarget_stop(stance)

    def result(self, sim) -> StopSummary:
        """How it went, from the logged rows: ``stopped`` (not fallen, torso speed below REST_SPEED_M_S over the
        last REST_WINDOW_S), the stopping time (from stop_at_s until the speed stays below REST_SPEED_M_S) and
        distance (torso x then minus at stop_at_s)."""
        log, strike, stop_at = sim.log_array(), self.strike, self.stop_at_s
        out = StopSummary(stop_at, strike.time_s if strike else None, strike.leg if strike else None)
        if log.shape[0] < 2 or sim.time <= stop_at:
            return out
        t, x = log[:, 0], log[:, sim.columns.index("torso_x")]
        speed = torso_speed(log, sim.columns)
        last = t >= t[-1] - REST_WINDOW_S
        out.final_speed_m_s = float(speed[last].max())
        out.stopped = bool(not sim.fell and strike is not None and t[-1] - stop_at >= REST_WINDOW_S
                           and out.final_speed_m_s < REST_SPEED_M_S)
        if out.stopped:
            moving = np.flatnonzero((speed >= REST_SPEED_M_S) & (t >= stop_at))
            i = moving[-1] + 1 if moving.size else int(np.searchsorted(t, stop_at))
            out.stopping_time_s = float(t[i] - stop_at)
            out.stopping_distance_m = float(x[i] - np.interp(stop_at, t, x))
        return out
