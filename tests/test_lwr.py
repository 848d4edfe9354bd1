"""Locally weighted regression: batch weighted least squares and the incremental update of eq 9."""

import numpy as np
import pytest

from bipedcli.core.dmp import basis, forcing, kernel_centres, kernel_widths
from bipedcli.core.lwr import IncrementalLWR, fit_batch, fit_incremental


def _data(n=300):
    phi = np.linspace(0, 2 * np.pi, n, endpoint=False)
    f = 1.2 * np.cos(phi) - 0.4 * np.sin(3 * phi) + 0.3 * np.cos(5 * phi + 0.2)
    return phi, basis(phi), f


def test_batch_fits_a_smooth_cycle():
    phi, v, f = _data()
    c, h = kernel_centres(25), kernel_widths(25, 0.5)
    w = fit_batch(phi, v, f, c, h)
    pred = forcing(phi, 1.0, w, c, h)
    assert np.sqrt(np.mean((pred - f) ** 2)) / np.ptp(f) < 0.01


def test_batch_recovers_exact_local_linear_models():
    """If every local model is the same linear map, each kernel recovers it exactly."""
    phi, v, _ = _data()
    c, h = kernel_centres(12), kernel_widths(12, 0.5)
    f = v @ np.array([0.8, -0.3])
    w = fit_batch(phi, v, f, c, h)
    assert np.allclose(w, [0.8, -0.3], atol=1e-8)


def test_incremental_with_lambda_one_converges_to_batch():
    phi, v, f = _data()
    c, h = kernel_centres(25), kernel_widths(25, 0.5)
    w_batch = fit_batch(phi, v, f, c, h)
    w1 = fit_incremental(phi, v, f, c, h, forgetting=1.0, epochs=1, p0=1e6)
    w20 = fit_incremental(phi, v, f, c, h, forgetting=1.0, epochs=20, p0=1e6)
    err1 = np.max(np.abs(w1 - w_batch))
    err20 = np.max(np.abs(w20 - w_batch))
    assert err20 < 1e-5 * np.max(np.abs(w_batch))
    assert err20 <= err1 + 1e-12


def test_forgetting_factor_tracks_a_changed_target():
    """With lambda < 1 old data is forgotten: after the target changes, the weights follow it."""
    phi, v, f = _data()
    c, h = kernel_centres(15), kernel_widths(15, 0.5)
    target = fit_batch(phi, v, -f, c, h)
    errors = {}
    for lam in (1.0, 0.95):
        model = IncrementalLWR(c, h, forgetting=lam)
        model.fit(phi, v, f, epochs=3)
        model.fit(phi, v, -f, epochs=1)
        errors[lam] = np.max(np.abs(model.w - target))
    # lambda = 1 averages 3 old passes with 1 new one: about half-way (error ~ 1.5 |w|)
    assert errors[1.0] > 0.5 * np.max(np.abs(target))
    assert errors[0.95] < 0.35 * errors[1.0]


@pytest.mark.slow
@pytest.mark.parametrize("method", ["batch", "incremental"])
def test_learned_primitive_fits_bundled_demo(method):
    from conftest import BUNDLED_DEMO

    from bipedcli.inputs.demonstration import load_demonstration
    from bipedcli.inputs.learn import learn
    from bipedcli.settings.config import Config

    cfg = Config()
    cfg.dmp.n_kernels = 25
    cfg.lwr.method = method
    res = learn(cfg, load_demonstration(BUNDLED_DEMO, cfg.demo))
    assert res.summary["fit_nrmse"]["hip"] <= 0.03
    assert res.summary["fit_nrmse"]["knee"] <= 0.03
