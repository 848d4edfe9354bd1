"""Period estimation (FFT, autocorrelation, harmonic refinement) on signals of known period."""

import numpy as np
import pytest
from conftest import gait_signals

from bipedcli.core.period import estimate_period
from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import PeriodConfig


@pytest.mark.slow
@pytest.mark.parametrize("period,cycles,noise,drift,rate,seed", [
    (1.17, 5.0, 0.0, 0.0, 100.0, 0),
    (1.17, 5.37, 1.0, 0.0, 100.0, 1),      # non-integer number of cycles, noise
    (0.83, 6.6, 2.0, 1.5, 60.0, 2),        # noise and drift, 60 Hz
    (1.62, 7.25, 0.5, -2.0, 120.0, 3),     # slow gait, drift down
    (0.55, 11.4, 3.0, 0.5, 200.0, 4),      # fast gait, heavy noise
])
def test_period_within_half_percent(period, cycles, noise, drift, rate, seed):
    t, hip, knee = gait_signals(period, cycles * period, rate=rate, noise=noise, drift=drift, seed=seed)
    est = estimate_period(t, [np.deg2rad(hip), np.deg2rad(knee)], PeriodConfig())
    assert abs(est.period_s - period) / period < 0.005
    # the two classic estimates are coarser but must point at the same fundamental
    assert abs(est.fft_s - period) / period < 0.03
    assert abs(est.autocorrelation_s - period) / period < 0.03


def test_report_selects_method():
    t, hip, knee = gait_signals(1.0, 6.3, noise=0.5)
    fft = estimate_period(t, [hip, knee], PeriodConfig(report="fft"))
    acf = estimate_period(t, [hip, knee], PeriodConfig(report="autocorrelation"))
    assert fft.period_s == fft.fft_s and acf.period_s == acf.autocorrelation_s


@pytest.mark.slow
def test_spectrum_peak_is_the_reported_fft_frequency():
    t, hip, knee = gait_signals(1.25, 8.0)
    est = estimate_period(t, [hip, knee], PeriodConfig())
    band = (est.freqs_hz > 0.3) & (est.freqs_hz < 2.5)
    f_peak = est.freqs_hz[band][np.argmax(est.power[band])]
    assert abs(f_peak - 1 / est.fft_s) <= (est.freqs_hz[1] - est.freqs_hz[0])


def test_constant_signal_is_refused():
    t = np.arange(0, 5, 0.01)
    with pytest.raises(BipedError, match="constant"):
        estimate_period(t, [np.ones_like(t), np.sin(t)], PeriodConfig())


def test_period_range_must_be_ordered():
    with pytest.raises(ValueError, match="min_period_s must be below"):
        PeriodConfig(min_period_s=2.0, max_period_s=1.0)
