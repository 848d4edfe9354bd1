"""The analysis checked against the walk itself: how fast a small push's deviation of omega_ref dies out in the
plain simulation (the one `biped walk` runs, heel strikes on the 1 ms grid), per stride, beside the dominant
Floquet multiplier of the stride map (floquet.json: ``walk_decay``).

From the converged gait (the sweep's snapshot), two forks walk on: one pushed for ``sweep.push_duration_s``
just after the snapshot, one not. After each left heel strike k the pushed fork's omega_ref differs from the
other's by d_k; once the fast modes have died out |d_k| ~ c |lambda|^k, so the decay per stride is exp of
the slope of ln |d_k| (a least-squares line). Only with frequency adaptation does omega_ref move at all.

A push of 1 mN shows the walk's own noise: on a smooth gait its deviation stays tiny; where it grows to
the size of a real push's tail (the free boom's dry bearing friction sticks and slips), twice its largest
value is a floor too, and the decay is fitted above it.

The walk detects heel strikes on the physics grid, so a measured step period moves in whole time steps dt
and omega_ref in quanta of K d(pi/T) = K omega^2 dt / pi (0.018 rad/s at K = 0.8, 1 ms): a deviation of a
few quanta no longer decays geometrically but stalls on that grid. Fitting such a tail measured the grid,
not the mode (on K = 0.8: 0.93 per stride against a multiplier of 0.84). So only deviations above
``FLOOR_QUANTA`` quanta are fitted, after the first ``SKIP`` strides, and the push is doubled (from the
given force) until at least ``FITTED`` strides stay above that floor.
"""

from __future__ import annotations

import math

import numpy as np

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.sweep import make_snapshot
from bipedcli.settings.config import Config
from bipedcli.sim.loop import WalkSimulation

#: strides walked after a push (at least 15, the issue's); at least FITTED of them above the floor are fitted
#: (a fast mode, about 0.8 per stride on the free boom, reaches the floor in about 10); the first SKIP are not
STRIDES, FITTED, SKIP = 30, 6, 2
#: the walk's own noise: the largest deviation after a push this small (N), times NOISE_MARGIN, is a floor too
TINY_PUSH_N, NOISE_MARGIN = 0.001, 2.0
#: fitted: deviations above this many quanta of omega_ref (see the module docstring)
FLOOR_QUANTA = 4.0
#: the largest push tried for a deviation that stays above the floor long enough (N)
MAX_PUSH_N = 16.0


def _left_omegas(sim: WalkSimulation, first: int) -> list[float]:
    return [s.omega_after for s in sim.strikes[first:] if s.leg == "L"]


def _deviations(cfg: Config, weights: WeightFile, snap: dict, force_n: float, strides: int) -> np.ndarray | None:
    """|omega_ref pushed - unpushed| after each left heel strike, or None when a walk fell."""
    sim = WalkSimulation(cfg, weights)
    runs = []
    for force in (0.0, force_n):
        sim.restore(snap)
        first = len(sim.strikes)  # a fresh simulation restored: its strikes start here
        t0 = sim.time + 0.05
        sim.push = (t0, t0 + cfg.sweep.push_duration_s, force)
        sim.run((strides + 3) * 2 * math.pi / sim.ctrl.omega_ref)
        sim.push = (0.0, 0.0, 0.0)
        if sim.fell:
            return None
        runs.append(_left_omegas(sim, first))
    n = min(len(runs[0]), len(runs[1]), strides)
    return np.abs(np.array(runs[1][:n]) - np.array(runs[0][:n]))


def walk_decay(cfg: Config, weights: WeightFile, force_n: float, strides: int = STRIDES,
               fitted: int = FITTED) -> dict:
    """The decay per stride of omega_ref's deviation after a push (from ``force_n``, N, forward) in the walk."""
    if not (cfg.cpg.phase_reset and cfg.cpg.adaptation):
        return {"decay_per_stride": None, "why": "no frequency adaptation: omega_ref does not move"}
    snap = make_snapshot(cfg, weights)
    omega = float(snap["ctrl"][2])  # CPGController.get_state: (phi, phi_ref, omega_ref, ...)
    quantum = cfg.cpg.adaptation_gain * omega ** 2 / math.pi * cfg.sim.timestep_s
    tiny = _deviations(cfg, weights, snap, TINY_PUSH_N, strides)
    noise = float(tiny.max()) if tiny is not None and tiny.size else 0.0  # what nothing at all grows to
    floor = max(FLOOR_QUANTA * quantum, NOISE_MARGIN * noise)
    force, d = force_n, None
    while force <= MAX_PUSH_N:
        d = _deviations(cfg, weights, snap, force, strides)
        if d is None:
            return {"decay_per_stride": None, "why": f"the walk fell after a push of {force:g} N"}
        k = np.arange(d.size)
        use = (k >= SKIP) & (d > floor)
        if use.sum() >= fitted:
            slope, _ = np.polyfit(k[use], np.log(d[use]), 1)
            return {"decay_per_stride": float(math.exp(slope)), "strides": int(d.size),
                    "fitted_strides": int(use.sum()), "push_n": force, "omega_quantum_rad_s": quantum,
                    "noise_rad_s": noise, "floor_rad_s": floor, "deviation_rad_s": d.tolist(),
                    "meaning": ("|omega_ref deviation| after each left heel strike of the plain walk, pushed minus "
                                "unpushed; the decay is exp of the slope of its log over the strides where it is "
                                f"above {FLOOR_QUANTA:g} quanta of omega_ref (heel strikes are detected on the "
                                "time step's grid)")}
        force *= 2
    return {"decay_per_stride": None, "why": f"no push up to {MAX_PUSH_N:g} N kept omega_ref's deviation above "
            f"{floor:.3g} rad/s for {fitted} strides", "deviation_rad_s": None if d is None else d.tolist()}


def agreement(max_abs: float | None, decay: dict, tolerance: float = 0.05) -> dict:
    """Does the dominant multiplier match the walk's decay? (the report flags a difference above ``tolerance``)"""
    rate = decay.get("decay_per_stride")
    if max_abs is None or rate is None:
        return {"difference": None, "agrees": None, "tolerance": tolerance}
    diff = abs(max_abs - rate)
    return {"difference": diff, "agrees": bool(diff <= tolerance), "tolerance": tolerance}
