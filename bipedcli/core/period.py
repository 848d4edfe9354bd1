"""Gait period of a demonstration: FFT power spectrum and autocorrelation (paper, Section 5).

Recordings are often only a few cycles long, so each raw estimate is refined:

- FFT: linear detrend, Hann window, zero padding to ``zero_pad`` times the record
  length, parabolic interpolation of the log power around the peak bin;
- autocorrelation: unbiased (divided by the overlap length N - lag), the first
  peak within 80% of the highest, parabolic interpolation of the lag;
- harmonic fit (the reported estimate by default): the frequency that minimises
  the residual of a least-squares fit of a drift line plus ``n_harmonics``
  harmonics to all joints at once, searched near the two estimates above. It is
  the maximum-likelihood estimate of a periodic signal in white noise, and unlike
  the spectral peak it is not biased by the window when only 2-3 cycles exist.

All joints are standardised and analysed together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bipedcli.infra.errors import BipedError
from bipedcli.settings.config import PeriodConfig


@dataclass
class PeriodEstimate:
    period_s: float
    fft_s: float
    autocorrelation_s: float
    harmonic_fit_s: float
    freqs_hz: np.ndarray
    power: np.ndarray

    @property
    def frequency_hz(self) -> float:
        return 1.0 / self.period_s


def _standardise(signals: list[np.ndarray], t: np.ndarray) -> np.ndarray:
    out = []
    for x in signals:
        x = np.asarray(x, float)
        x = x - np.polyval(np.polyfit(t, x, 1), t)
        s = x.std()
        if s <= 1e-12:
            raise BipedError("signal is constant: no period can be estimated")
        out.append(x / s)
    return np.array(out)


def _parabolic(y_m1: float, y0: float, y_p1: float) -> float:
    """Offset in (-0.5, 0.5) bins of the vertex of the parabola through three samples."""
    den = y_m1 - 2 * y0 + y_p1
    return 0.0 if den == 0 else float(np.clip(0.5 * (y_m1 - y_p1) / den, -0.5, 0.5))


def power_spectrum(x: np.ndarray, rate_hz: float, zero_pad: int) -> tuple[np.ndarray, np.ndarray]:
    """Summed Hann-windowed, zero-padded power spectrum of standardised rows of ``x``."""
    n = x.shape[1]
    nfft = 1 << int(np.ceil(np.log2(n * zero_pad)))
    spec = np.abs(np.fft.rfft(x * np.hanning(n), nfft, axis=1)) ** 2
    return np.fft.rfftfreq(nfft, 1.0 / rate_hz), spec.sum(axis=0)


def fft_period(freqs: np.ndarray, power: np.ndarray, cfg: PeriodConfig) -> float:
    band = np.nonzero((freqs >= 1.0 / cfg.max_period_s) & (freqs <= 1.0 / cfg.min_period_s))[0]
    if band.size < 3:
        raise BipedError("recording too short for the period band")
    i = int(band[np.argmax(power[band])])
    i = min(max(i, 1), power.size - 2)
    lp = np.log(power[i - 1:i + 2] + 1e-300)
    f = freqs[i] + _parabolic(*lp) * (freqs[1] - freqs[0])
    return 1.0 / f


def autocorrelation_period(x: np.ndarray, rate_hz: float, cfg: PeriodConfig) -> float:
    n = x.shape[1]
    nfft = 1 << int(np.ceil(np.log2(2 * n)))
    f = np.fft.rfft(x, nfft, axis=1)
    acf = np.fft.irfft(np.abs(f) ** 2, nfft, axis=1)[:, :n].sum(axis=0)
    acf = acf / (n - np.arange(n))  # unbiased
    acf /= acf[0]
    lo = max(int(np.floor(cfg.min_period_s * rate_hz)), 1)
    hi = min(int(np.ceil(cfg.max_period_s * rate_hz)), int(0.8 * n))
    if hi - lo < 3:
        raise BipedError("recording too short to estimate the period by autocorrelation")
    seg = acf[lo:hi + 1]
    peaks = [k for k in range(1, seg.size - 1) if seg[k] >= seg[k - 1] and seg[k] > seg[k + 1] and seg[k] > 0]
    if not peaks:
        raise BipedError("no periodicity found: the autocorrelation has no peak in the gait-period range")
    best = max(seg[k] for k in peaks)
    k = next(k for k in peaks if seg[k] >= 0.8 * best)
    lag = lo + k + _parabolic(seg[k - 1], seg[k], seg[k + 1])
    return lag / rate_hz


def _harmonic_residual(freq: float, t: np.ndarray, x: np.ndarray, n_harm: int) -> float:
    w = 2 * np.pi * freq * t
    cols = [np.ones_like(t), t - t.mean()]
    for h in range(1, n_harm + 1):
        cols += [np.cos(h * w), np.sin(h * w)]
    a = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(a, x.T, rcond=None)
    return float(np.sum((x.T - a @ coef) ** 2))


def harmonic_fit_period(t: np.ndarray, x: np.ndarray, rate_hz: float, guesses: list[float], cfg: PeriodConfig) -> float:
    from scipy.optimize import minimize_scalar  # here, not at import: scipy.optimize is slow to import

    best_f, best_r = None, np.inf
    for g in guesses:
        f0 = 1.0 / g
        n_harm = max(1, min(cfg.n_harmonics, int(0.45 * rate_hz / f0)))
        grid = np.linspace(0.9 * f0, 1.1 * f0, 81)
        res = [_harmonic_residual(f, t, x, n_harm) for f in grid]
        j = int(np.argmin(res))
        lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
        opt = minimize_scalar(_harmonic_residual, bounds=(lo, hi), args=(t, x, n_harm), method="bounded",
                              options={"xatol": 1e-7 * f0})
        if opt.fun < best_r:
            best_f, best_r = float(opt.x), float(opt.fun)
    return 1.0 / best_f


def estimate_period(t: np.ndarray, signals: list[np.ndarray], cfg: PeriodConfig) -> PeriodEstimate:
    """Estimate the common period of ``signals`` sampled at the uniform times ``t``."""
    t = np.asarray(t, float)
    rate = 1.0 / float(t[1] - t[0])
    x = _standardise(signals, t)
    freqs, power = power_spectrum(x, rate, cfg.zero_pad)
    p_fft = fft_period(freqs, power, cfg)
    p_acf = autocorrelation_period(x, rate, cfg)
    p_fit = harmonic_fit_period(t, x, rate, [p_acf, p_fft], cfg)
    chosen = {"harmonic_fit": p_fit, "fft": p_fft, "autocorrelation": p_acf}[cfg.report]
    return PeriodEstimate(period_s=chosen, fft_s=p_fft, autocorrelation_s=p_acf, harmonic_fit_s=p_fit,
                          freqs_hz=freqs, power=power)
