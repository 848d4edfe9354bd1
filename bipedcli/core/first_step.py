"""The hand-designed first step from standing (paper, Section 5: "We manually designed the desired
trajectory for the initial step of locomotion from a standing position at rest, and the proposed
CPG controller is activated at heel contact of the first step").

The paper does not give the script; ours, in joint space with minimum-jerk blends:

1. settle: stand at rest in double support, left foot ahead (front hip/knee), right behind
   (rear hip/knee), both feet on the ground (a robot with ankles: each sole flat, and
   still flat at the end of the shift, unless first_step.front/rear_ankle_rad give angles
   to hold until the swing) and the centre of mass between them. The default
   rear knee is the one that puts both feet level (``double_support_rear_knee``): the robot
   stands still, a statically stable start, so a small perturbation of the initial posture
   (``sim.init_noise_rad``, seed > 0) is absorbed instead of growing. (A stance on the front
   foot alone, the rear foot in the air and the centre of mass behind the stance foot, tips
   backward from t = 0: the state at the lift-off, and so whether the CPG catches the gait,
   then depends on the seed.)
2. shift: the front hip extends (the body rolls forward over the front foot) while the rear
   knee flexes and lifts the rear foot;
3. swing: the rear (right) leg swings forward through a knee flexion of ``swing_knee_rad`` and
   ends exactly in the CPG's own posture at the hand-over phase (right heel strike, phi_ref =
   pi + alpha), which the script holds until the right heel strikes, so the CPG takes over
   without a jump in the desired angles. With the defaults the right heel strikes about 0.1 s
   after the swing ends: the script does not wait long in the hand-over posture for the robot
   to tip onto the right foot (such a wait depends on the hand-over posture, i.e. on the
   weights and on cpg.reset_offset_rad).
"""

from __future__ import annotations

import numpy as np

from bipedcli.core.controller import PAPER_LAYOUT
from bipedcli.settings.config import FirstStepConfig


def _minjerk(s: float) -> tuple[float, float]:
    """Minimum-jerk blend 10s^3 - 15s^4 + 6s^5 and its derivative, s in [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10 - 15 * s + 6 * s * s), 30 * s * s * (1 - s) ** 2


def posture(layout, front: dict[str, float], rear: dict[str, float], front_leg: int = 0) -> list[float]:
    """Joint angles (``layout``'s order: a ``JointLayout`` or the robot's description) with the ``front``
    leg's angles by kind and the other leg's from ``rear``."""
    return [(front if leg == front_leg else rear)[k] for leg, k in zip(layout.leg_of, layout.kinds)]


def flat_ankle(hip: float, knee: float, pitch: float = 0.0) -> float:
    """The ankle angle (dorsiflexion positive, 0 = foot perpendicular to the shank) that puts the sole level at the
    torso's ``pitch`` (forward lean positive): the shank leans hip - knee - pitch from the vertical, the foot must
    turn back by as much."""
    return knee - hip + pitch


def initial_ankles(cfg: FirstStepConfig) -> tuple[float, float]:
    """The front and rear ankle of the initial posture: first_step.front/rear_ankle_rad, or each sole flat."""
    p = cfg.torso_pitch_rad  # the initial posture's (0 for the bundled robots)
    fa = flat_ankle(cfg.front_hip_rad, cfg.front_knee_rad, p) if cfg.front_ankle_rad is None else cfg.front_ankle_rad
    ra = flat_ankle(cfg.rear_hip_rad, cfg.rear_knee_rad, p) if cfg.rear_ankle_rad is None else cfg.rear_ankle_rad
    return fa, ra


def shifted_ankles(cfg: FirstStepConfig) -> tuple[float, float]:
    """The ankles at the end of the shift: the config's angles held, or each sole still flat (the front foot
    stays flat on the ground as the body rolls over it; the rear sole parallel to the ground as it lifts)."""
    p = cfg.torso_pitch_rad
    fa = flat_ankle(cfg.shift_front_hip_rad, cfg.front_knee_rad, p) if cfg.front_ankle_rad is None else cfg.front_ankle_rad
    ra = (flat_ankle(cfg.shift_rear_hip_rad, cfg.shift_rear_knee_rad, p) if cfg.rear_ankle_rad is None
          else cfg.rear_ankle_rad)
    return fa, ra


class FirstStep:
    """Desired joint angles (one per joint of ``layout``, the left leg in front) and velocities over time.

    ``initial``: the standing posture (the simulation starts there, perturbed for seed > 0);
    ``lift_s``: end of the shift (a right heel strike before it does not start the CPG);
    ``end_s``: end of the swing, from which on the target is ``handover`` (held, zero velocity).
    """

    def __init__(self, cfg: FirstStepConfig, handover: list[float], layout=PAPER_LAYOUT, trajectory=None,
                 alpha: float = 0.0, initial: list[float] | None = None):
        if cfg.mode == "trajectory":
            self._played(cfg, trajectory, alpha, initial)
            return
        kn = cfg.front_knee_rad
        # a robot with ankles: each sole flat in the initial and the shifted posture (or the config's angles, held)
        fa, ra = initial_ankles(cfg)
        sfa, sra = shifted_ankles(cfg)
        self.initial = posture(layout, {"hip": cfg.front_hip_rad, "knee": kn, "ankle": fa},
                               {"hip": cfg.rear_hip_rad, "knee": cfg.rear_knee_rad, "ankle": ra})
        shifted = posture(layout, {"hip": cfg.shift_front_hip_rad, "knee": kn, "ankle": sfa},
                          {"hip": cfg.shift_rear_hip_rad, "knee": cfg.shift_rear_knee_rad, "ankle": sra})
        # the swing's middle: the hips (and ankles) halfway to the hand-over, the rear knee flexed
        knees = posture(layout, {"hip": 0.0, "knee": kn, "ankle": 0.0}, {"hip": 0.0, "knee": cfg.swing_knee_rad, "ankle": 0.0})
        mid = [knees[i] if k == "knee" else 0.5 * (shifted[i] + handover[i]) for i, k in enumerate(layout.kinds)]
        self.keys = np.array([self.initial, self.initial, shifted, mid, list(handover)], float)
        t1 = cfg.settle_s
        t2 = t1 + cfg.shift_s
        self.times = np.array([0.0, t1, t2, t2 + 0.5 * cfg.swing_s, t2 + cfg.swing_s])
        self.end_s = float(self.times[-1])
        self.lift_s = t2

    def _played(self, cfg: FirstStepConfig, trajectory, alpha: float, initial: list[float] | None) -> None:
        """mode trajectory: ``trajectory(phi_ref)`` (the CPG's posture) played from alpha to pi + alpha over step_s,
        minimum jerk in phase, after holding ``initial`` (default: the posture at alpha) for settle_s."""
        n = 24
        phis = alpha + np.pi * np.array([_minjerk(k / n)[0] for k in range(n + 1)])
        keys = [list(initial) if initial is not None else trajectory(alpha)] + [trajectory(p) for p in phis]
        self.initial = keys[0]
        t1 = cfg.settle_s
        self.times = np.concatenate([[0.0, t1], t1 + cfg.step_s * np.arange(1, n + 1) / n])
        self.keys = np.array([keys[0], keys[0]] + keys[2:], float)
        self.end_s = float(self.times[-1])
        self.lift_s = t1 + 0.5 * cfg.step_s
        self._linear = True

    def target(self, t: float) -> tuple[list[float], list[float]]:
        if getattr(self, "_linear", False) and t < self.end_s:  # the played trajectory: piecewise linear in time
            k = max(0, min(int(np.searchsorted(self.times, t, side="right")) - 1, len(self.times) - 2))
            span = self.times[k + 1] - self.times[k]
            a, b = self.keys[k], self.keys[k + 1]
            if k == 0:  # the settle: held
                return a.tolist(), [0.0] * len(a)
            s = (t - self.times[k]) / span
            return (a + s * (b - a)).tolist(), ((b - a) / span).tolist()
        if t >= self.end_s:
            return self.keys[-1].tolist(), [0.0] * len(self.initial)
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        k = max(0, min(k, len(self.times) - 2))
        span = self.times[k + 1] - self.times[k]
        if span <= 0:
            return self.keys[k + 1].tolist(), [0.0] * len(self.initial)
        s, ds = _minjerk((t - self.times[k]) / span)
        a, b = self.keys[k], self.keys[k + 1]
        return (a + s * (b - a)).tolist(), (ds / span * (b - a)).tolist()


def double_support_rear_knee(bot, front_hip: float, front_knee: float, rear_hip: float,
                             tol: float = 1e-6, pitch: float = 0.0) -> float | None:
    """The rear knee that puts both feet level (double support) at torso pitch ``pitch``, or None (ankles: soles flat).

    ``bot``: a ``robot.Biped`` (its posture is overwritten). With the rear thigh behind the torso
    (``rear_hip`` <= 0) knee flexion raises the rear foot monotonically, so a bisection on
    [0, 1.5] rad; None when even a straight rear knee leaves the rear foot above the front one.
    """
    def rise(knee: float) -> float:  # with ankles: each sole flat
        bot.set_posture(*posture(bot.desc, {"hip": front_hip, "knee": front_knee,
                                            "ankle": flat_ankle(front_hip, front_knee)},
                                 {"hip": rear_hip, "knee": knee, "ankle": flat_ankle(rear_hip, knee)}), pitch=pitch)
        (_, z_front), (_, z_rear) = bot.foot_positions()
        return float(z_rear - z_front)

    lo, hi = 0.0, 1.5
    if rise(lo) > 0 or rise(hi) < 0:
        return None
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if rise(mid) > 0 else (mid, hi)
    return 0.5 * (lo + hi)


def played_start(bot, desc, cfg, trajectory) -> tuple[list[float] | None, float]:
    """first_step.mode trajectory: the initial posture and torso pitch, (None, 0.0) for mode script.

    The posture is the CPG's at the left heel strike (``trajectory(alpha)``, phi_ref = alpha), its rear (right) knee
    the one that puts both feet level (a robot without ankles; the straightest knee if even that leaves the rear foot
    high); the pitch, the boom's pitch not locked, lean_gain times the mean of the hips (1: both thighs symmetric about
    the vertical, the gait's own lean). ``bot``: a ``robot.Biped`` (its posture is overwritten), ``desc`` its description.
    """
    if cfg.first_step.mode != "trajectory":
        return None, 0.0
    q = trajectory(cfg.cpg.reset_offset_rad)
    kinds, legs = desc.kinds, desc.leg_of
    at = {(legs[i], k): q[i] for i, k in enumerate(kinds)}
    pitch = 0.0 if cfg.robot.boom.pitch == "locked" else 0.5 * (at[(0, "hip")] + at[(1, "hip")]) * cfg.first_step.lean_gain
    if "ankle" in kinds:
        return q, pitch
    knee = double_support_rear_knee(bot, at[(0, "hip")], at[(0, "knee")], at[(1, "hip")], pitch=pitch)
    knee = 0.0 if knee is None else knee
    return [knee if (legs[i] == 1 and k == "knee") else v for i, (v, k) in enumerate(zip(q, kinds))], pitch
