"""The analysis checked against the walk itself: how fast a small push's deviation of omega_ref dies out in the
plain simulation (the one `biped walk` runs, heel strikes on the 1 ms grid), per stride, beside the dominant
Floquet multiplier of the stride map (floquet.json: ``walk_decay``).

From the converged gait (the sweep's snapshot), two forks walk on: one pushed for ``sweep.push_duration_s``
with a small force just after the snapshot, one not. After each left heel strike k the pushed fork's
omega_ref differs from the other's by d_k; once the fast modes have died out |d_k| ~ c |lambda|^k, so the
decay per stride is exp of the slope of ln |d_k| over the last strides (a least-squares line). Only with
frequency adaptation does omega_ref move at all (without it: no decay to measure).
"""

from __future__ import annotations

import math

import numpy as np

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.sweep import make_snapshot
from bipedcli.settings.config import Config
from bipedcli.sim.loop import WalkSimulation

#: strides walked after the push, and the last ones the decay is fitted over (the issue: at least 15)
STRIDES, FITTED = 24, 16
#: a deviation below this (rad/s) is numerical noise, not a decay
FLOOR = 1e-10


def _left_omegas(sim: WalkSimulation, first: int) -> list[float]:
    return [s.omega_after for s in sim.strikes[first:] if s.leg == "L"]


def walk_decay(cfg: Config, weights: WeightFile, force_n: float, strides: int = STRIDES,
               fitted: int = FITTED) -> dict:
    """The decay per stride of omega_ref's deviation after a push of ``force_n`` (N, forward) in the walk."""
    if not (cfg.cpg.phase_reset and cfg.cpg.adaptation):
        return {"decay_per_stride": None, "why": "no frequency adaptation: omega_ref does not move"}
    snap = make_snapshot(cfg, weights)
    sim = WalkSimulation(cfg, weights)
    runs = []
    for force in (0.0, force_n):
        sim.restore(snap)
        first = len(sim.strikes)  # a fresh simulation restored: its strikes start here
        t0 = sim.time + 0.05
        sim.push = (t0, t0 + cfg.sweep.push_duration_s, force)
        period = 2 * math.pi / sim.ctrl.omega_ref  # a stride
        sim.run((strides + 3) * period)
        sim.push = (0.0, 0.0, 0.0)
        if sim.fell:
            return {"decay_per_stride": None, "why": f"the walk fell after a push of {force:g} N"}
        runs.append(_left_omegas(sim, first))
    n = min(len(runs[0]), len(runs[1]), strides)
    d = np.abs(np.array(runs[1][:n]) - np.array(runs[0][:n]))
    k = np.arange(n)
    use = (k >= n - fitted) & (d > FLOOR)
    if use.sum() < 3:
        return {"decay_per_stride": None, "why": "the deviation vanished within a few strides", "deviation": d.tolist()}
    slope, _ = np.polyfit(k[use], np.log(d[use]), 1)
    return {"decay_per_stride": float(math.exp(slope)), "strides": int(n), "fitted_strides": int(use.sum()),
            "push_n": force_n, "deviation_rad_s": d.tolist(),
            "meaning": ("|omega_ref deviation| after each left heel strike of the plain walk, pushed minus unpushed; "
                        "the decay is exp of the slope of its log over the last strides")}


def agreement(max_abs: float | None, decay: dict, tolerance: float = 0.05) -> dict:
    """Does the dominant multiplier match the walk's decay? (the report flags a difference above ``tolerance``)"""
    rate = decay.get("decay_per_stride")
    if max_abs is None or rate is None:
        return {"difference": None, "agrees": None, "tolerance": tolerance}
    diff = abs(max_abs - rate)
    return {"difference": diff, "agrees": bool(diff <= tolerance), "tolerance": tolerance}
