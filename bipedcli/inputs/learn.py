"""Learning from a demonstration (paper, Section 3.2): demo -> period -> cycle -> f_target -> LWR weights.

1. The period T comes from ``period.estimate_period`` (FFT and autocorrelation).
2. Each sample gets a phase: 0 at each heel strike of the demonstrated leg, rising
   linearly to 2 pi at the next (per-stride time normalisation), extrapolated
   with T before the first and after the last strike.
3. A Fourier series in phase is fitted to each joint: the mean cycle, periodic
   and smooth, with exact derivatives.
4. f_target (eq 8) is evaluated on ``lwr.samples`` phases, the local models are
   fitted (batch or eq 9), and the DMP (eq 1-7) is integrated at the demo's
   omega with r0 = 1 to measure how well it reproduces the cycle.

The left leg uses the same shapes half a period later (Section 4.1): nothing
separate is learned for it. One DMP is learned per joint kind the demonstration
has: hip and knee, and the ankle when the file gives one (the period and the
kinematic heel strikes still come from hip and knee only, so the ankle changes
nothing of the hip and knee weights).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bipedcli import __version__
from bipedcli.core.dmp import (
    TWO_PI,
    FourierCycle,
    RhythmicDMP,
    basis,
    forcing_target,
    kernel_centres,
    kernel_widths,
)
from bipedcli.core.lwr import fit_batch, fit_incremental
from bipedcli.core.period import PeriodEstimate, estimate_period
from bipedcli.core.weights import VERSION, JointPrimitive, WeightFile
from bipedcli.infra.errors import BipedError
from bipedcli.infra.outputs import provenance
from bipedcli.inputs.demonstration import Demonstration
from bipedcli.inputs.events import heel_strikes
from bipedcli.settings.config import Config

#: the joints the period is estimated from, always learned
JOINTS = ("hip", "knee")
CYCLE_POINTS = 101


@dataclass
class LearnResult:
    demo: Demonstration
    estimate: PeriodEstimate
    strikes: np.ndarray
    strike_source: str
    phase: np.ndarray  # phase of each demo sample (unwrapped)
    weights: WeightFile
    summary: dict


def sample_phase(t: np.ndarray, strikes: np.ndarray, period: float) -> np.ndarray:
    """Unwrapped phase of each time: 2 pi k at the k-th strike, linear between, slope 2pi/T outside."""
    omega = TWO_PI / period
    if strikes.size == 1:
        return omega * (t - strikes[0])
    knots_t = np.concatenate([[strikes[0] - period], strikes, [strikes[-1] + period]])
    knots_p = TWO_PI * np.arange(-1, strikes.size + 1)
    phase = np.interp(t, knots_t, knots_p)
    before, after = t < knots_t[0], t > knots_t[-1]
    phase[before] = knots_p[0] + omega * (t[before] - knots_t[0])
    phase[after] = knots_p[-1] + omega * (t[after] - knots_t[-1])
    return phase


def nrmse(a: np.ndarray, b: np.ndarray) -> float:
    """RMS(a - b) / range(b)."""
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.ptp(b))


#: the range of a walking joint's mean angle (rad, flexion positive) outside which a sign or unit is probably wrong
PLAUSIBLE_MEAN_RAD = {"hip": (-0.6, 0.8), "knee": (0.0, 1.2), "ankle": (-0.5, 0.5)}


def plausibility(means: dict[str, float], fmt: str, signs: dict[str, int] | None = None) -> list[str]:
    """Warnings for a learned joint whose mean is outside the physiological range of walking, naming the option
    that flips its sign (``demo.csv.knee_sign``, ``demo.mot.knee_sign``, ...; ``signs``: their values now) or
    the markers that define it."""
    out = []
    for kind, (lo, hi) in PLAUSIBLE_MEAN_RAD.items():
        m = means.get(kind)
        if m is None or lo <= m <= hi:
            continue
        if fmt in ("csv", "mot"):
            now = (signs or {}).get(kind, 1)
            fix = f"its sign is demo.{fmt}.{kind}_sign (now {now}): try --set demo.{fmt}.{kind}_sign={-now}"
        elif fmt == "walk":
            fix = "a walk's angles are the robot's own, flexion positive: check the robot's robot.signs and zeros"
        else:
            fix = f"check the markers that define it (demo.markers.*) and the axes (demo.{fmt}.forward_axis)"
        out.append(f"the learned {kind} angle has mean {m:+.2f} rad, outside walking's {lo:g} to {hi:g} rad "
                   f"({'dorsiflexion' if kind == 'ankle' else 'flexion'} positive): probably a sign or unit mistake; {fix}")
    return out


def _signs(cfg: Config, fmt: str) -> dict[str, int]:
    cols = getattr(cfg.demo, fmt, None)
    return {"hip": getattr(cols, "hip_sign", 1), "knee": getattr(cols, "knee_sign", 1),
            "ankle": getattr(cols, "ankle_sign", 1)}


def demo_joints(demo: Demonstration) -> list[tuple[str, np.ndarray]]:
    """The joint kinds of the demonstration, in order: hip, knee, and ankle when it has one."""
    out = [("hip", demo.hip), ("knee", demo.knee)]
    if demo.ankle is not None:
        out.append(("ankle", demo.ankle))
    return out


def learn(cfg: Config, demo: Demonstration) -> LearnResult:
    est = estimate_period(demo.t, [demo.hip, demo.knee], cfg.period)
    period = est.period_s
    cycles = demo.duration_s / period
    if cycles < cfg.demo.min_cycles:
        raise BipedError(f"{demo.path}: only {cycles:.2f} gait cycles (period {period:.3f} s over "
                         f"{demo.duration_s:.2f} s); need at least {cfg.demo.min_cycles:g}")
    strikes, source = heel_strikes(demo, period, cfg.demo.heel_strike, cfg.demo.markers.force_threshold,
                                   cfg.demo.kinematic_delay_cycle)
    phase = sample_phase(demo.t, strikes, period)

    k = cfg.dmp.n_kernels
    centres, widths = kernel_centres(k), kernel_widths(k, cfg.dmp.overlap)
    phi = TWO_PI * np.arange(cfg.lwr.samples) / cfg.lwr.samples
    v = basis(phi, 1.0)
    grid = np.linspace(0.0, TWO_PI, CYCLE_POINTS)
    omega = TWO_PI / period
    joints = {}
    for name, y in demo_joints(demo):
        cycle = FourierCycle.fit(phase, y, cfg.dmp.cycle_harmonics)
        y_m = cycle.mean
        f_t = forcing_target(cycle, phi, cfg.dmp.alpha_z, cfg.dmp.beta_z, y_m)
        if cfg.lwr.method == "batch":
            w = fit_batch(phi, v, f_t, centres, widths)
        else:
            w = fit_incremental(phi, v, f_t, centres, widths, cfg.lwr.forgetting, cfg.lwr.epochs, cfg.lwr.p0)
        dmp = RhythmicDMP(w, centres, widths, cfg.dmp.alpha_z, cfg.dmp.beta_z, y_m, cfg.dmp.mu)
        demo_cycle = cycle(grid)
        dmp_cycle = dmp.steady_cycle(grid, omega)
        if not (np.isfinite(y_m) and np.all(np.isfinite(w)) and np.all(np.isfinite(dmp_cycle))):
            raise BipedError(f"learning the {name} DMP gave non-finite values: check the demonstration's units "
                             "and the dmp/lwr settings")
        joints[name] = JointPrimitive(y_m=y_m, weights=[tuple(map(float, row)) for row in w],
                                      fit_nrmse=nrmse(dmp_cycle, demo_cycle),
                                      demo_cycle=demo_cycle.tolist(), dmp_cycle=dmp_cycle.tolist())


    prov = provenance({"demo": demo.sha256})
    prov["demo_path"] = demo.path
    prov["config"] = cfg.model_dump(mode="json")
    weights = WeightFile(version=VERSION, period_s=period, frequency_hz=1.0 / period, omega_rad_s=omega,
                         heel_strike_source=source, alpha_z=cfg.dmp.alpha_z, beta_z=cfg.dmp.beta_z,
                         mu=cfg.dmp.mu, centres=centres.tolist(), widths=widths.tolist(),
                         cycle_phase=grid.tolist(), joints=joints, provenance=prov)
    strides = np.diff(strikes)
    summary = {
        "period_s": period,
        "frequency_hz": 1.0 / period,
        "period_estimates": {"fft": est.fft_s, "autocorrelation": est.autocorrelation_s,
                             "harmonic_fit": est.harmonic_fit_s, "reported": cfg.period.report},
        "reference_stride_s": float(strides.mean()) if strides.size else None,
        "heel_strikes_s": strikes.tolist(),
        "heel_strike_source": source,
        "n_cycles": cycles,
        "joints": list(joints),
        "fit_nrmse": {n: j.fit_nrmse for n, j in joints.items()},
        "y_m_rad": {n: j.y_m for n, j in joints.items()},
        "warnings": plausibility({n: j.y_m for n, j in joints.items()}, demo.format, _signs(cfg, demo.format)),
        "range_deg": {n: float(np.rad2deg(np.ptp(j.demo_cycle))) for n, j in joints.items()},
        "n_kernels": k,
        "lwr_method": cfg.lwr.method,
        "demo": {"path": demo.path, "format": demo.format, "sha256": demo.sha256,
                 "rate_hz": demo.rate_hz, "duration_s": demo.duration_s, "notes": list(demo.notes)},
        "package_version": __version__,
    }
    return LearnResult(demo, est, strikes, source, phase, weights, summary)
