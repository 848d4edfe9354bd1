"""Partial phase resetting (cpg.reset_gain k): phi_ref <- phi_ref + k (phi_robot + alpha - phi_ref) at heel strike."""

import math

import numpy as np
import pytest
from conftest import bundled_weights

from bipedcli.core.controller import CPGController
from bipedcli.core.phase_reset import reset_phase
from bipedcli.settings.config import load_config
from bipedcli.sim.loop import WalkSimulation


@pytest.fixture(scope="module")
def weights():
    cfg = load_config()
    return bundled_weights(cfg)


@pytest.mark.parametrize("k", [0.0, 0.3, 0.5, 1.0])
def test_a_heel_strike_moves_phi_ref_by_k_of_the_way(weights, k):
    cfg = load_config(None, [f"cpg.reset_gain={k}"])
    ctrl = CPGController(cfg, weights, np.array([1.5, 3.0, 1.5, 3.0]), 0.001)
    ctrl.start(0.0)
    ctrl.phi_ref = 10.0  # two turns and a bit: the jump is by the wrapped difference
    target = reset_phase(1, cfg.cpg.reset_offset_rad)
    d = (target - 10.0 + math.pi) % (2 * math.pi) - math.pi
    ctrl.heel_strike(1, None)
    assert ctrl.phi_ref == pytest.approx(10.0 + k * d, abs=1e-12)
    if k == 1.0:
        assert math.isclose(ctrl.phi_ref % (2 * math.pi), target, abs_tol=1e-12)


def test_full_gain_is_the_papers_reset_and_zero_is_none(weights):
    """k = 1 reproduces the default walk bit for bit; k = 0 walks like resetting switched off."""
    def log(*sets):
        sim = WalkSimulation(load_config(None, list(sets)), weights)
        sim.run(6.0, log_every=5)
        return sim.log_array()

    assert np.array_equal(log(), log("cpg.reset_gain=1.0"), equal_nan=True)
    assert np.array_equal(log("cpg.reset_gain=0", "cpg.adaptation=false"),
                          log("cpg.phase_reset=false", "cpg.adaptation=false"), equal_nan=True)
