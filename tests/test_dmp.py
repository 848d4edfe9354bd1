"""The rhythmic DMP against the paper's equations (1-8)."""

import numpy as np
import pytest

from bipedcli.core.dmp import (
    TWO_PI,
    FourierCycle,
    RhythmicDMP,
    activations,
    basis,
    forcing,
    forcing_target,
    kernel_centres,
    kernel_widths,
)


def test_kernels_are_eq7_on_the_circle():
    c, h = kernel_centres(8), kernel_widths(8, 0.5)
    assert np.allclose(c, np.arange(8) * TWO_PI / 8)
    # neighbouring kernels cross at the requested overlap, half-way between centres
    assert np.allclose(activations(np.pi / 8, c, h)[[0, 1]], 0.5)
    # eq 7 with mod(phi, 2pi): phi and phi + 2pi give the same activations, no seam at 0 / 2pi
    phi = np.array([0.1, 1.0, 6.2])
    assert np.allclose(activations(phi, c, h), activations(phi + TWO_PI, c, h))
    assert np.isclose(activations(-0.05, c, h)[0], activations(0.05, c, h)[0])


def test_forcing_is_eq6_weighted_average_of_local_models():
    rng = np.random.default_rng(0)
    c, h = kernel_centres(10), kernel_widths(10, 0.5)
    w = rng.normal(size=(10, 2))
    phi, r = 2.3, 0.7
    psi = np.exp(-h * np.array([((phi - ck + np.pi) % TWO_PI - np.pi) ** 2 for ck in c]))
    v = np.array([r * np.cos(phi), r * np.sin(phi)])
    expected = np.sum(psi * (w @ v)) / np.sum(psi)
    assert np.isclose(forcing(phi, r, w, c, h), expected)
    # f is linear in r (v = r [cos, sin]): amplitude scaling by r0
    assert np.isclose(forcing(phi, 2 * r, w, c, h), 2 * expected)


def test_forcing_target_equals_integrated_z_demo_of_eq8():
    """Closed-form periodic f_target equals tau*dy/dt - z with z integrated from eq 8."""
    phi = np.linspace(0, TWO_PI, 400, endpoint=False)
    y = 0.3 + 0.2 * np.cos(phi) + 0.1 * np.sin(2 * phi + 0.5)
    cyc = FourierCycle.fit(phi, y, 4)
    a, b, y_m, omega = 25.0, 6.25, 0.3, 5.0
    # integrate tau dz/dt = a (b (y_m - y) - z) over 8 cycles with y the demo cycle
    dt = 1e-4
    t = np.arange(0, 8 * TWO_PI / omega, dt)
    ph = omega * t
    yy = cyc(ph)
    z = 0.0
    zs = np.empty_like(t)
    for i in range(t.size):
        zs[i] = z
        z += dt * omega * a * (b * (y_m - yy[i]) - z)
    last = t > 7 * TWO_PI / omega
    f_num = cyc(ph[last], derivative=1) - zs[last]  # tau dy/dt = dy/dphi
    f_closed = forcing_target(cyc, ph[last], a, b, y_m)
    assert np.max(np.abs(f_num - f_closed)) < 1e-3 * np.ptp(f_closed)


def _learned_dmp(y_m=0.3):
    """A DMP whose forcing term is fitted to a known cycle (through the batch LWR)."""
    from bipedcli.core.lwr import fit_batch

    phi = np.linspace(0, TWO_PI, 500, endpoint=False)
    cyc = FourierCycle.fit(phi, y_m + 0.25 * np.cos(phi) + 0.08 * np.sin(2 * phi), 3)
    c, h = kernel_centres(30), kernel_widths(30, 0.5)
    w = fit_batch(phi, basis(phi), forcing_target(cyc, phi, 25, 6.25, y_m), c, h)
    return RhythmicDMP(w, c, h, 25.0, 6.25, y_m), cyc


def test_rollout_reproduces_and_scales_amplitude_frequency_offset():
    dmp, cyc = _learned_dmp()
    grid = np.linspace(0, TWO_PI, 64, endpoint=False)
    base = dmp.steady_cycle(grid, omega=5.0)
    assert np.max(np.abs(base - cyc(grid))) < 2e-3
    # amplitude: r0 scales the oscillation about y_m
    half = dmp.steady_cycle(grid, omega=5.0, r0=0.5)
    assert np.allclose(half - 0.3, 0.5 * (base - 0.3), atol=2e-3)
    # offset: y_m shifts the whole cycle
    shifted = dmp.steady_cycle(grid, omega=5.0, y_m=0.5)
    assert np.allclose(shifted, base + 0.2, atol=2e-3)
    # frequency: the same shape over phase at any omega (tau = 1/omega scales time)
    fast = dmp.steady_cycle(grid, omega=9.0)
    assert np.allclose(fast, base, atol=2e-3)
    t, phi, r, y = dmp.rollout(1.0, 1e-3, omega=9.0)
    assert np.allclose(phi, 9.0 * t)


def test_amplitude_converges_to_r0_by_eq2():
    dmp, _ = _learned_dmp()
    t, _, r, _ = dmp.rollout(2.0, 1e-3, omega=5.0, r0=0.7, r_init=0.1)
    assert np.allclose(r, 0.7 + (0.1 - 0.7) * np.exp(-dmp.mu * 5.0 * t))


@pytest.mark.parametrize("deriv", [0, 1, 2])
def test_fourier_cycle_derivatives(deriv):
    phi = np.linspace(0, TWO_PI, 300, endpoint=False)
    cyc = FourierCycle.fit(phi, np.sin(3 * phi) + 0.5, 5)
    expected = [np.sin(3 * phi) + 0.5, 3 * np.cos(3 * phi), -9 * np.sin(3 * phi)][deriv]
    assert np.allclose(cyc(phi, deriv), expected, atol=1e-9)


def test_steady_state_tables_match_integrated_limit_cycle():
    """The FFT limit cycle of eq 4-5 equals the output of integrating the DMP for many cycles."""
    from bipedcli.core.dmp import steady_state_tables

    dmp, _ = _learned_dmp(y_m=0.0)
    n = 512
    grid = TWO_PI * np.arange(n) / n
    y_tab, z_tab = steady_state_tables(dmp.shape_table(n), dmp.alpha_z, dmp.beta_z)
    y_int = dmp.steady_cycle(grid, omega=4.0, r0=1.0, y_m=0.0)
    assert np.max(np.abs(y_tab - y_int)) < 1e-4
    # eq 5 on the cycle: z = tau dy/dt - f, with tau dy/dt = dy/dphi
    dy = (np.roll(y_tab, -1) - np.roll(y_tab, 1)) / (2 * TWO_PI / n)
    assert np.allclose(z_tab, dy - dmp.shape_table(n), atol=1e-3)
