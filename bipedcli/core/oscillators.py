"""Coupled phase oscillators of the CPG (paper, Section 4.1, eq 10-11).

Joints i = 0 left hip, 1 left knee, 2 right hip, 3 right knee (the paper's 1-4; any robot's
joints leg by leg, see ``bipedcli.robot.description``)::

    dphi_i/dt = omega_i + kappa sum_j C_ij sin(phi_j - phi_i)
                        + k_ref sin(phi_ref + psi_i - phi_i)          (10)

C (eq 11) puts the links of a leg in phase and the legs in anti-phase. The last
term couples each limb oscillator to the reference oscillator, with psi = 0 for
the left leg and pi for the right (phi1 = phi2 = phi_ref, phi3 = phi4 = phi_ref +
pi); the paper does not give its form: a sin() coupling with gain k_ref, like (10).
"""

from __future__ import annotations

import numpy as np

#: eq 11 (the paper's 5-link biped): +1 in phase, -1 anti-phase
C = np.array([[0, 1, -1, -1],
              [1, 0, -1, -1],
              [-1, -1, 0, 1],
              [-1, -1, 1, 0]], dtype=float)

#: desired phase of each limb oscillator relative to phi_ref
REFERENCE_OFFSETS = np.array([0.0, 0.0, np.pi, np.pi])


def coupling_matrix(leg_of) -> np.ndarray:
    """Eq 11 for any legs: C_ij = +1 for two joints of one leg, -1 for joints of different legs, 0 on the
    diagonal; ``leg_of``: each joint's leg (``coupling_matrix((0, 0, 1, 1))`` is ``C``)."""
    leg = np.asarray(leg_of)
    out = np.where(leg[:, None] == leg[None, :], 1.0, -1.0)
    np.fill_diagonal(out, 0.0)
    return out


def phase_velocity(phi: np.ndarray, omega: np.ndarray, kappa: float, phi_ref: float | None = None,
                   k_ref: float = 0.0, coupling: np.ndarray = C,
                   offsets: np.ndarray = REFERENCE_OFFSETS) -> np.ndarray:
    """dphi_i/dt of eq 10 plus the reference coupling."""
    phi = np.asarray(phi, float)
    diff = phi[None, :] - phi[:, None]  # phi_j - phi_i
    dphi = np.asarray(omega, float) + kappa * np.sum(coupling * np.sin(diff), axis=1)
    if phi_ref is not None and k_ref:
        dphi = dphi + k_ref * np.sin(phi_ref + offsets - phi)
    return dphi


def integrate(phi0, omega, kappa: float, duration: float, dt: float = 1e-3, omega_ref: float | None = None,
              phi_ref0: float = 0.0, k_ref: float = 0.0):
    """Euler integration of the oscillators (and of phi_ref at omega_ref); returns t, phi (n, 4), phi_ref (n,)."""
    n = int(round(duration / dt))
    phi = np.array(phi0, float)
    phi_ref = float(phi_ref0)
    out, out_ref = np.empty((n + 1, phi.size)), np.empty(n + 1)
    out[0], out_ref[0] = phi, phi_ref
    for i in range(n):
        use_ref = phi_ref if omega_ref is not None else None
        phi = phi + dt * phase_velocity(phi, omega, kappa, use_ref, k_ref)
        if omega_ref is not None:
            phi_ref += dt * omega_ref
        out[i + 1], out_ref[i + 1] = phi, phi_ref
    return dt * np.arange(n + 1), out, out_ref


def wrap(x):
    """Angle to [-pi, pi)."""
    return np.mod(np.asarray(x) + np.pi, 2 * np.pi) - np.pi
