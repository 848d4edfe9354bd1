"""Rhythmic dynamical movement primitive (paper, Section 3.1, eq 1-7).

Canonical system (one phase oscillator per joint)::

    tau dphi/dt = 1                      (1)   i.e. dphi/dt = omega = 1/tau   (3)
    tau dr/dt   = -mu (r - r0)           (2)

Transformation system (output y is the desired joint angle)::

    tau dz/dt = alpha_z (beta_z (y_m - y) - z)        (4)
    tau dy/dt = z + f(v, phi)                          (5)

with v = [r cos phi, r sin phi] and the local linear models::

    f(v, phi) = sum_k Psi_k w_k^T v / sum_k Psi_k      (6)
    Psi_k     = exp(-h_k d(phi, c_k)^2)                (7)

``d`` is the circular distance between mod(phi, 2pi) and c_k (our choice: the
paper writes mod(phi, 2pi) - c_k, which leaves a seam at 0 = 2pi; on the circle
the learned cycle is smooth everywhere). Because v is linear in r, f = r g(phi):
amplitude is scaled by r0, frequency by omega and offset by y_m independently.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------- kernels (eq 7)
def kernel_centres(n: int) -> np.ndarray:
    """c_k = 2 pi k / n, k = 0..n-1."""
    return TWO_PI * np.arange(n) / n


def kernel_widths(n: int, overlap: float) -> np.ndarray:
    """h_k such that neighbouring kernels cross at ``overlap``: exp(-h (pi/n)^2) = overlap."""
    return np.full(n, -np.log(overlap) / (np.pi / n) ** 2)


def circular_distance(phi: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Signed distance of mod(phi, 2pi) to each centre, wrapped to [-pi, pi): shape (..., K)."""
    d = np.mod(np.asarray(phi, float)[..., None], TWO_PI) - c
    return np.mod(d + np.pi, TWO_PI) - np.pi


def activations(phi: np.ndarray, centres: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """Psi_k(phi) of eq 7, shape (..., K)."""
    return np.exp(-widths * circular_distance(phi, centres) ** 2)


def basis(phi: np.ndarray, r: np.ndarray | float = 1.0) -> np.ndarray:
    """v = [r cos phi, r sin phi], shape (..., 2)."""
    phi = np.asarray(phi, float)
    r = np.broadcast_to(np.asarray(r, float), phi.shape)
    return np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)


def forcing(phi: np.ndarray, r, weights: np.ndarray, centres: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """f(v, phi) of eq 6 for weights of shape (K, 2)."""
    psi = activations(phi, centres, widths)
    local = basis(phi, r) @ np.asarray(weights).T  # (..., K): w_k^T v
    return np.sum(psi * local, axis=-1) / np.sum(psi, axis=-1)


# --------------------------------------------------------------------------- a periodic cycle
@dataclass
class FourierCycle:
    """y(phi) = Re sum_n C_n exp(i n phi), n = 0..H: a smooth periodic demo cycle."""

    coeffs: np.ndarray  # complex, shape (H+1,)

    @classmethod
    def fit(cls, phi: np.ndarray, y: np.ndarray, n_harmonics: int) -> "FourierCycle":
        """Least-squares Fourier series of samples y at phases phi (any number of cycles)."""
        cols = [np.ones_like(phi)]
        for n in range(1, n_harmonics + 1):
            cols += [np.cos(n * phi), np.sin(n * phi)]
        sol, *_ = np.linalg.lstsq(np.column_stack(cols), y, rcond=None)
        c = np.empty(n_harmonics + 1, complex)
        c[0] = sol[0]
        c[1:] = sol[1::2] - 1j * sol[2::2]
        return cls(c)

    @property
    def harmonics(self) -> np.ndarray:
        return np.arange(self.coeffs.size)

    def __call__(self, phi: np.ndarray, derivative: int = 0) -> np.ndarray:
        """y(phi), or its ``derivative``-th derivative with respect to phi."""
        c = self.coeffs * (1j * self.harmonics) ** derivative
        return np.real(np.exp(1j * np.multiply.outer(np.asarray(phi, float), self.harmonics)) @ c)

    @property
    def mean(self) -> float:
        return float(self.coeffs[0].real)


def forcing_target(cycle: FourierCycle, phi: np.ndarray, alpha_z: float, beta_z: float, y_m: float) -> np.ndarray:
    """f_target = tau dy_demo/dt - z_demo (eq 8) on the periodic steady state.

    With tau d/dt = d/dphi, harmonic n of tau dz/dt = alpha_z (beta_z (y_m - y) - z)
    gives Z_n = alpha_z beta_z (y_m [n=0] - C_n) / (alpha_z + i n); so
    F_n = i n C_n - Z_n. This is exactly the z_demo of eq 8 integrated over many
    cycles, without its start-up transient.
    """
    n = cycle.harmonics
    y_m_term = np.where(n == 0, y_m, 0.0)
    z = alpha_z * beta_z * (y_m_term - cycle.coeffs) / (alpha_z + 1j * n)
    f = 1j * n * cycle.coeffs - z
    return np.real(np.exp(1j * np.multiply.outer(np.asarray(phi, float), n)) @ f)


def steady_state_tables(g: np.ndarray, alpha_z: float, beta_z: float) -> tuple[np.ndarray, np.ndarray]:
    """The limit cycle (Y, Z) of eq 4-5 for f = g(phi) on an equispaced phase grid, with y_m = 0.

    Harmonic n (tau d/dt = d/dphi = i n): i n Z = -alpha_z beta_z Y - alpha_z Z and
    i n Y = Z + G, so Y = G / (i n + alpha_z beta_z / (alpha_z + i n)), Z = i n Y - G.
    With amplitude r0 and offset y_m the cycle is y = y_m + r0 Y, z = r0 Z.
    """
    n = np.fft.fftfreq(g.size, 1.0 / g.size)
    gk = np.fft.fft(g)
    yk = gk / (1j * n + alpha_z * beta_z / (alpha_z + 1j * n))
    return np.real(np.fft.ifft(yk)), np.real(np.fft.ifft(1j * n * yk - gk))


# --------------------------------------------------------------------------- the primitive
@dataclass
class RhythmicDMP:
    """One joint's rhythmic DMP: eq 1-7 with learned local models ``weights`` (K, 2)."""

    weights: np.ndarray
    centres: np.ndarray
    widths: np.ndarray
    alpha_z: float
    beta_z: float
    y_m: float
    mu: float = 1.0

    def f(self, phi, r=1.0) -> np.ndarray:
        return forcing(phi, r, self.weights, self.centres, self.widths)

    def shape_table(self, n: int) -> np.ndarray:
        """g(phi) = f(v, phi) / r on n equally spaced phases of [0, 2pi): f = r g(phi)."""
        return self.f(TWO_PI * np.arange(n) / n, 1.0)

    def rollout(self, duration: float, dt: float, omega: float, r0: float = 1.0, y_m: float | None = None,
                phi0: float = 0.0, r_init: float | None = None, y0: float | None = None, z0: float = 0.0):
        """Integrate eq 1-5 at constant omega; returns t, phi, r, y.

        Eq 1-2 are solved in closed form (phi = phi0 + omega t, r relaxes to r0
        exponentially at rate mu omega); the linear (z, y) system of eq 4-5 is
        integrated by RK4 with f evaluated at the exact phase and amplitude.
        Amplitude is scaled by r0, frequency by omega and offset by y_m.
        """
        y_m = self.y_m if y_m is None else y_m
        r_init = r0 if r_init is None else r_init
        n = int(round(duration / dt))
        t_half = 0.5 * dt * np.arange(2 * n + 1)
        phi_half = phi0 + omega * t_half
        r_half = r0 + (r_init - r0) * np.exp(-self.mu * omega * t_half)
        f_half = self.f(phi_half, r_half)
        a, b = self.alpha_z, self.beta_z
        z, y = float(z0), float(y_m if y0 is None else y0)
        ys = np.empty(n + 1)
        ys[0] = y
        for i in range(n):
            f0, f1, f2 = f_half[2 * i], f_half[2 * i + 1], f_half[2 * i + 2]
            k1z, k1y = omega * a * (b * (y_m - y) - z), omega * (z + f0)
            z2, y2 = z + 0.5 * dt * k1z, y + 0.5 * dt * k1y
            k2z, k2y = omega * a * (b * (y_m - y2) - z2), omega * (z2 + f1)
            z3, y3 = z + 0.5 * dt * k2z, y + 0.5 * dt * k2y
            k3z, k3y = omega * a * (b * (y_m - y3) - z3), omega * (z3 + f1)
            z4, y4 = z + dt * k3z, y + dt * k3y
            k4z, k4y = omega * a * (b * (y_m - y4) - z4), omega * (z4 + f2)
            z += dt / 6.0 * (k1z + 2 * k2z + 2 * k3z + k4z)
            y += dt / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y)
            ys[i + 1] = y
        return t_half[::2], phi_half[::2], r_half[::2], ys

    def steady_cycle(self, phi_grid: np.ndarray, omega: float, r0: float = 1.0, y_m: float | None = None,
                     cycles: int = 6, steps_per_cycle: int = 1000) -> np.ndarray:
        """The output y over the last of ``cycles`` integrated periods, sampled at ``phi_grid``."""
        period = TWO_PI / omega
        dt = period / steps_per_cycle
        _, phi, _, y = self.rollout(cycles * period, dt, omega, r0=r0, y_m=y_m, r_init=r0)
        last = slice(-steps_per_cycle - 1, None)
        ph = phi[last] - TWO_PI * (cycles - 1)
        return np.interp(np.mod(phi_grid, TWO_PI), ph, y[last])
