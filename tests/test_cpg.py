"""The CPG on its own, without the robot: oscillator coupling (eq 10-11), phase reset and adaptation (eq 17-20)."""

import math

import numpy as np
import pytest

from bipedcli.core.oscillators import C, integrate, phase_velocity, wrap
from bipedcli.core.phase_reset import (
    adapt_frequency,
    adaptation_gain,
    entrained_frequency,
    measured_frequency,
    reset_phase,
)


def test_coupling_matrix_is_eq11():
    assert np.array_equal(C, C.T) and np.all(np.diag(C) == 0)
    assert C[0, 1] == 1 and C[2, 3] == 1          # links of a leg in phase
    assert C[0, 2] == C[0, 3] == C[1, 2] == C[1, 3] == -1  # legs in anti-phase


def test_phase_differences_converge_to_C_relations():
    """From random phases, eq 10 drives phi1-phi2 -> 0, phi3-phi4 -> 0, phi1-phi3 -> pi, phi2-phi4 -> pi."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        phi0 = rng.uniform(0, 2 * np.pi, 4)
        _, phi, _ = integrate(phi0, omega=np.full(4, 6.0), kappa=2.0, duration=6.0)
        p = phi[-1]
        assert abs(wrap(p[0] - p[1])) < 1e-3 and abs(wrap(p[2] - p[3])) < 1e-3
        assert abs(abs(wrap(p[0] - p[2])) - np.pi) < 1e-3 and abs(abs(wrap(p[1] - p[3])) - np.pi) < 1e-3
        # once locked, every oscillator runs at the common frequency
        v = phase_velocity(p, np.full(4, 6.0), 2.0)
        assert np.allclose(v, 6.0, atol=1e-3)


def test_reference_coupling_locks_left_to_phi_ref_and_right_half_a_cycle_later():
    _, phi, ref = integrate([0.3, 2.0, 4.0, 1.0], omega=np.full(4, 7.0), kappa=2.0, duration=5.0,
                            omega_ref=7.0, phi_ref0=1.0, k_ref=7.0)
    assert np.allclose(wrap(phi[-1] - (ref[-1] + np.array([0, 0, np.pi, np.pi]))), 0.0, atol=1e-3)


def test_phase_velocity_is_eq10_term_by_term():
    phi = np.array([0.1, 0.5, 3.0, 2.5])
    omega = np.array([5.0, 5.1, 4.9, 5.2])
    kappa = 1.5
    expected = [omega[i] + kappa * sum(C[i, j] * math.sin(phi[j] - phi[i]) for j in range(4)) for i in range(4)]
    assert np.allclose(phase_velocity(phi, omega, kappa), expected)


def test_reset_is_eq17_with_offset_of_eq20():
    assert reset_phase(0) == 0.0 and reset_phase(1) == pytest.approx(math.pi)
    assert reset_phase(0, 0.8) == pytest.approx(0.8)
    assert reset_phase(1, 0.8) == pytest.approx(math.pi + 0.8)


def test_adaptation_is_eq18_19():
    # T = 0.387 s stepping period -> omega_measured = pi / T
    assert measured_frequency(0.387) == pytest.approx(math.pi / 0.387)
    w = adapt_frequency(4.83, 0.387, 0.5)
    assert w == pytest.approx(4.83 + 0.5 * (math.pi / 0.387 - 4.83))
    # iterating converges geometrically to pi / T (8.12 rad/s for the paper's 0.387 s)
    for K in (0.2, 0.5, 0.8):
        w, errs = 4.83, []
        for _ in range(60):
            w = adapt_frequency(w, 0.387, K)
            errs.append(abs(w - math.pi / 0.387))
        assert errs[-1] < 1e-5
        assert errs[1] / errs[0] == pytest.approx(1 - K)


def test_annealed_gain():
    assert adaptation_gain(1, 0.5, True, 0.05) == pytest.approx(0.05)
    assert adaptation_gain(10, 0.5, True, 0.05) == pytest.approx(0.005)
    assert adaptation_gain(10, 0.5, False, 0.05) == 0.5


def test_entrainment_of_two_coupled_oscillators_eq12_13():
    """Integrate eq 12 and compare the locked frequency and phase difference with eq 13."""
    w1, w2, k1, k2 = 5.0, 6.0, 2.0, 3.0
    p1, p2, dt = 0.0, 1.0, 1e-3
    for _ in range(20000):
        p1, p2 = p1 + dt * (w1 + k1 * math.sin(p2 - p1)), p2 + dt * (w2 + k2 * math.sin(p1 - p2))
    w_star, psi_star = entrained_frequency(w1, w2, k1, k2)
    rate = w1 + k1 * math.sin(p2 - p1)
    assert rate == pytest.approx(w_star, abs=1e-6)
    # eq 13 is the small-difference approximation: sin(psi) = (w2 - w1)/(K1 + K2)
    assert math.sin(wrap(p2 - p1)) == pytest.approx(psi_star, abs=1e-6)


def test_frequency_adaptation_eq15_drives_phase_difference_to_zero():
    w1, w2, k1, k2, K = 5.0, 6.0, 2.0, 3.0, 1.0
    p1, p2, dt = 0.0, 1.0, 1e-3
    for _ in range(40000):
        p1, p2, w1 = (p1 + dt * (w1 + k1 * math.sin(p2 - p1)), p2 + dt * (w2 + k2 * math.sin(p1 - p2)),
                      w1 + dt * K * (w2 - w1))
    assert w1 == pytest.approx(w2, abs=1e-6)
    assert abs(wrap(p2 - p1)) < 1e-4


@pytest.mark.slow
def test_dmps_converge_to_their_steady_state():
    """From a perturbed start (y, z and the amplitude r off the cycle), CPGController.step's DMPs (eq 2,
    4-5) settle on the limit cycle y = y_m + r0 Y(phi), z = r0 Z(phi) of steady_state_tables; started on
    it they stay on it."""
    from conftest import BUNDLED_DEMO

    from bipedcli.core.controller import CPGController
    from bipedcli.inputs.demonstration import load_demonstration
    from bipedcli.inputs.learn import learn
    from bipedcli.settings.config import load_config

    cfg = load_config()
    w = learn(cfg, load_demonstration(BUNDLED_DEMO, cfg.demo)).weights
    c = CPGController(cfg, w, np.array([1.5, 3.0, 1.5, 3.0]), dt=1e-3)

    def error():
        out = []
        for i in range(4):
            y, z = c.tables.steady_state(c.kinds[i], c.phi[i], c.r0, c.y_m[i])
            out.append(max(abs(c.y[i] - y), abs(c.z[i] - z) / 10))
        return max(out)

    c.start(0.7)
    assert error() < 1e-9
    for _ in range(2000):
        c.step()
    on_cycle = error()
    assert on_cycle < 5e-3  # Euler at 1 kHz on the tabulated cycle
    c.y = [y + d for y, d in zip(c.y, (0.3, -0.4, 0.2, 0.5))]
    c.z = [z - 2.0 for z in c.z]
    c.r = 0.4 * c.r0
    assert error() > 0.2
    errs = []
    for _ in range(5):
        for _ in range(1000):
            c.step()
        errs.append(error())
    assert max(errs) < 2 * on_cycle + 1e-6  # back on the cycle within a second, and staying there
    assert c.r == pytest.approx(c.r0, rel=1e-6)
