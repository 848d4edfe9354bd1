"""Phase resetting and frequency adaptation at heel strike (paper, Section 4.2, eq 12-20).

At each heel strike n (the CPG and the robot as two coupled oscillators, eq 14-16
discretised)::

    phi_ref <- phi_robot + alpha                       (17), (20)
    omega_ref^{n+1} = omega_ref^n + K (omega_measured^n - omega_ref^n)   (18)
    omega_measured^n = pi / T_measured^n               (19)

phi_robot = 0 at a left heel strike and pi at a right one; T_measured is the time
since the previous heel strike (of the other leg): half an oscillator period.
K is constant, or annealed K = K0 / n. All limb oscillators take omega_ref^{n+1}.
"""

from __future__ import annotations

import math

LEFT, RIGHT = 0, 1
ROBOT_PHASE = (0.0, math.pi)  # phi_robot at a left / right heel strike


def reset_phase(leg: int, alpha: float = 0.0) -> float:
    """phi_ref after a heel strike of ``leg`` (eq 17 with the offset of eq 20), in [0, 2pi)."""
    return (ROBOT_PHASE[leg] + alpha) % (2.0 * math.pi)


def measured_frequency(step_period: float) -> float:
    """omega_measured = pi / T_measured (eq 19): one step is half an oscillator period."""
    return math.pi / step_period


def adapt_frequency(omega_ref: float, step_period: float, gain: float) -> float:
    """omega_ref^{n+1} (eq 18)."""
    return omega_ref + gain * (measured_frequency(step_period) - omega_ref)


def adaptation_gain(n: int, gain: float, anneal: bool, k0: float) -> float:
    """K for the n-th update (n >= 1): constant, or K0 / n when annealed."""
    return k0 / max(n, 1) if anneal else gain


def entrained_frequency(w1: float, w2: float, k1: float, k2: float) -> tuple[float, float]:
    """Two coupled oscillators (eq 12-13): (omega*, psi*) = ((K2 w1 + K1 w2)/(K1+K2), (w2 - w1)/(K1+K2))."""
    return (k2 * w1 + k1 * w2) / (k1 + k2), (w2 - w1) / (k1 + k2)
