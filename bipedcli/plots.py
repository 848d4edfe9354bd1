"""Figures (matplotlib, headless), returned as PNG bytes so outputs are written atomically."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def to_png(fig, dpi: int = 110) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def learn_figure(result) -> bytes:
    """Demo vs DMP reproduction (hip, knee), the recording with heel strikes, and the power spectrum."""
    demo, est, w = result.demo, result.estimate, result.weights
    grid = np.rad2deg(np.array(w.cycle_phase))
    fig, ax = plt.subplots(2, 2, figsize=(11, 7))
    wrapped = np.rad2deg(np.mod(result.phase, 2 * np.pi))
    for a, name, y in ((ax[0, 0], "hip", demo.hip), (ax[0, 1], "knee", demo.knee)):
        j = w.joints[name]
        a.plot(wrapped, np.rad2deg(y), ".", ms=2, color="0.65", label="demo samples")
        a.plot(grid, np.rad2deg(j.demo_cycle), "k-", lw=2, label="demo mean cycle")
        a.plot(grid, np.rad2deg(j.dmp_cycle), "--", color="tab:red", lw=1.6, label="DMP reproduction")
        a.set_title(f"{name}: fit NRMSE = {j.fit_nrmse:.4f}")
        a.set_xlabel("phase (deg), 0 = heel strike")
        a.set_ylabel(f"{name} flexion (deg)")
        a.set_xlim(0, 360)
        a.legend(fontsize=8)
    a = ax[1, 0]
    a.plot(demo.t, np.rad2deg(demo.hip), label="hip")
    a.plot(demo.t, np.rad2deg(demo.knee), label="knee")
    for s in result.strikes:
        a.axvline(s - 0.0, color="k", lw=0.8, ls=":")
    a.set_title(f"demonstration ({demo.format}); dotted: heel strikes ({result.strike_source})")
    a.set_xlabel("time (s)")
    a.set_ylabel("angle (deg)")
    a.legend(fontsize=8)
    a = ax[1, 1]
    band = est.freqs_hz <= 4.0
    a.semilogy(est.freqs_hz[band], est.power[band] + 1e-12, color="tab:blue")
    a.axvline(1 / est.fft_s, color="tab:green", ls="--", label=f"FFT peak {1 / est.fft_s:.3f} Hz")
    a.axvline(1 / est.autocorrelation_s, color="tab:orange", ls=":", label=f"autocorr. {1 / est.autocorrelation_s:.3f} Hz")
    a.axvline(est.frequency_hz, color="tab:red", lw=1, label=f"reported {est.frequency_hz:.3f} Hz (T = {est.period_s:.3f} s)")
    a.set_title("power spectrum (hip + knee, standardised)")
    a.set_xlabel("frequency (Hz)")
    a.legend(fontsize=8)
    fig.tight_layout()
    return to_png(fig)
