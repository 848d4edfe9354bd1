"""The analysis checked against the walk itself: how fast a small push's deviation of omega_ref dies out in the
plain simulation (the one `biped walk` runs, heel strikes on the 1 ms grid), per stride, beside the dominant
Floquet multiplier of the stride map (floquet.json: ``walk_decay``).

From the converged gait (the sweep's snapshot) and from ``STARTS`` - 1 later points of the unpushed walk,
``SPACING`` strides apart, two forks walk on: one pushed for ``sweep.push_duration_s`` from where phi_ref next
reaches ``PUSH_PHASE_RAD``, one not. After each left heel strike k the pushed fork's omega_ref differs from the
other's by d_k; the d_k are averaged over the starts (signed), and once the fast modes have died out
|mean d_k| ~ c |lambda|^k, so the decay per stride is exp of the slope of ln |mean d_k| (a least-squares line;
``decay_se``: its jackknife standard error over the starts). Only with frequency adaptation does omega_ref move.

Why a mean over starts (issue 28, the defaults at K = 0.2, 1 ms): one walk is one sample of its own noise. Its
heel strikes are met on the grid, so a 1 mN push moves a detected step period by 1-6 ms within two strides (and a
0.5 N push by 6-18 ms where its linear share is 7-15 ms): from the push on, the two forks meet their touchdowns at
other sub-steps, each a jump of K d(pi/T) in omega_ref, and the slow complex pair (0.94 +- 0.096i, 61 strides a
turn) integrates those jumps into a wander of 0.04-0.11 rad/s (the unpushed walk's omega_ref wanders over
7.97-8.14 rad/s for 120 strides without a trend: the warm-up is converged, in the mean). The former check (one
walk, a 1 mN push's largest deviation as its noise) read 1.020 there against the map's 0.955; the same walk,
followed 120 strides, peaks at 0.316 rad/s at stride 25 (the flat 0.30-0.33 of strides 17-30), crosses zero near
stride 45, undershoots to -0.08 near 60 and comes back: a slow mode plus a noise excursion, not a state that
settles elsewhere. The warm-up's snapshot is one point of that wander (omega_ref 8.13 rad/s against the fixed
point's 8.03), and across 24 starts a walk's deviation at stride 20 goes with its start's omega_ref (correlation
0.73) and at stride 10 against the unpushed walk's own drift over those strides (-0.77): the reference's wander is
in each d_k. Over 24 starts 7 strides apart the mean deviation after the same 0.5 N push peaks at
0.241 rad/s at strides 11-12 and is 0.075 at stride 29, the map's forks' 0.237 and 0.056; fitted over strides
2-29 0.976 +- 0.009 against the map's 0.970, while the 24 single walks gave 0.85 to 1.03. On K = 0.8 a 0.5 N push
sends 2 of 16 walks off the gait (their omega_ref 1.2-1.8 rad/s away after 30 strides and growing), and the map's
forks are far from J^k there (1.02 against 0.94): so the push starts at ``FIRST_PUSH`` of the given force and grows
(:func:`next_push`) until the mean's rate is known to within half the tolerance (``resolved``), the smallest push the
walk resolves being the one nearest the linear range. The noise makes a single walk's rate spread by 0.03-0.05
per stride on these gaits, so a check of one walk says ``agrees: false`` by chance (tests/test_floquet.py models it).

The walk detects heel strikes on the physics grid, so a measured step period moves in whole time steps dt
and omega_ref in quanta of K d(pi/T) = K omega^2 dt / pi (0.018 rad/s at K = 0.8, 1 ms): a deviation of a
few quanta no longer decays geometrically but stalls on that grid. Fitting such a tail measured the grid,
not the mode (on K = 0.8: 0.93 per stride against a multiplier of 0.84). So only mean deviations above
``FLOOR_QUANTA`` quanta and above ``NOISE_MARGIN`` times their largest standard error are fitted, from
stride ``SKIP`` on until the mean is below that floor for two strides in a row (a later excursion above it is
its noise), and the push is raised until at least ``FITTED`` strides stay above the floor and the rate is resolved,
each next push scaled from the last one's result (:func:`next_push`: the deviation grows with the push, the
walk's noise does not), at least by ``PUSH_STEP``.

That fitted rate is the dominant multiplier only when the slowest mode is one real multiplier well apart from
the rest. On the former free-boom defaults it was a complex pair nearly at one point (0.689 +- 0.033i: its eigenvectors nearly
parallel, almost a Jordan block), and a deviation there goes as |lambda|^k (A cos k theta + B sin k theta) with
theta = 0.05, i.e. nearly k |lambda|^k over the first dozen strides: a log-line over strides 2-12 gives 0.78-0.81
for |lambda| = 0.69, in the plain walk and in the stride map's own forks and in J^k alike. So the walk is compared
with what the stride map predicts for the same measurement (:func:`predicted_decay`): the same push (force, phase
of phi_ref) on the fixed point, the aligned fork's own strides after it, omega_ref's deviation fitted by the same
rule (:func:`fit_decay`) over the same strides.

Not J^k: the multipliers describe the map only near its fixed point, and the walk's push can be past that. On the
spring boom at alpha = 0.3 (issue 28) the map's slow mode shrinks by 0.757 per stride for deviations of omega_ref
below about 1e-3 rad/s (a touchdown moved by less than about one time step) and by 0.82-0.85 from 5e-3 to 0.3 rad/s,
in the forks' strides as in the walk (0.837), while a deviation the walk can measure is above 4 quanta (0.056
rad/s): J^k predicted 0.761 and the check failed. No state is missing from the map (restarted from each section of a
pushed fork it reproduces that fork's next section to 1e-12); its local slope is the 1 ms grid's (the forks' aligned
steps: max |lambda| 0.757, 0.805, 0.828 at 1, 0.5, 0.25 ms, while the walk stays at 0.837, 0.837, 0.822 and the
forks' strides after its push at 0.822, 0.825, 0.827; with the touchdowns met at 0.1, 0.3, 0.5, 0.7, 0.9 of a step
before the grid point: 0.824, 0.790, 0.757, 0.860, 0.821, where the walk meets them at every phase: a sawtooth whose
jump, near 0.57, is where a switch of the stance foot's friction pyramid (an edge turning on 243 steps after its
touchdown, met on the grid and not aligned) crosses a grid point;
configs/studies/floquet_timestep.yaml). J^k's fit is kept beside
(``jacobian_decay_per_stride``), and ``linear`` says whether the walk's push is inside the map's linear range. With
the mean over starts (16, one walk's spread 0.010 rad/s there): the walk 0.832 +- 0.003 at 1 ms against the forks'
0.823 and J^k's 0.763; at 0.5 and 0.25 ms 0.839 / 0.829 and 0.835 / 0.832, linear. On the defaults at K 0.2, 0.5,
0.8 and 1, 0.5, 0.25 ms all nine agree and are linear (configs/studies/floquet_defaults.yaml), at K 0.2 for pushes
at 0.3, 1.2, 2.5, 4.0 and 5.5 rad of phi_ref too (differences 0.006-0.027, within 1.4 standard errors); the spring
boom 0.904 +- 0.004 / 0.889, push_fit 0.801 +- 0.010 / 0.789, locked_boom 0.896 +- 0.017 / 0.877.
"""

from __future__ import annotations

import math

import numpy as np

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.sweep import make_snapshot
from bipedcli.robot.model import sim_timestep
from bipedcli.settings.config import Config
from bipedcli.sim.loop import WalkSimulation
from bipedcli.sim.records import NO_PUSH, Push

#: strides walked after a push (at least 15, the issue's); at least FITTED of them above the floor are fitted
#: (a fast mode, about 0.8 per stride on the free boom, reaches the floor in about 10); the first SKIP are not
STRIDES, FITTED, SKIP = 30, 6, 2
#: the walk is pushed from STARTS points of the converged walk, SPACING strides apart (after the warm-up's
#: snapshot), and the deviations are averaged: one walk's deviation carries its own grid noise (see the docstring)
STARTS, SPACING = 16, 10
#: fitted: deviations above NOISE_MARGIN times the mean's largest standard error, and above FLOOR_QUANTA quanta
#: of omega_ref (see the module docstring)
NOISE_MARGIN, FLOOR_QUANTA = 2.0, 4.0
#: the first push tried is this fraction of the given force (N): the smallest push that the mean can follow for
#: FITTED strides is the one nearest the linear range (on the defaults at K = 0.8 a 0.5 N push sends 2 of 16 walks
#: off the gait, omega_ref 1-2 rad/s away after 30 strides; 0.25 N none)
FIRST_PUSH = 0.25
#: the push grows until NOISE_MARGIN standard errors of the walk's rate are within this (the check's tolerance):
#: a difference of the tolerance is then seen
RESOLVED = 0.05
#: the largest push tried for a deviation that stays above the floor long enough (N)
MAX_PUSH_N = 16.0
#: the push grows by this factor until the deviation stays above the floor long enough: sqrt 2, not 2 (on the
#: free boom a fast decay needs more than 2 N where 4 N, past the smallest tolerated push, falls)
PUSH_STEP = math.sqrt(2.0)
#: the next push is scaled from this one's result (the deviation grows with the push, the walk's noise does not):
#: the push that would put FITTED strides of the mean above its floor (no fit yet) or bring NOISE_MARGIN standard
#: errors of the rate within RESOLVED (a fit), times JUMP_MARGIN; at least PUSH_STEP and at most JUMP_MAX times
#: this one (on the spring boom the sqrt 2 climb ran 0.125, 0.177, 0.25 N without a fit before 0.35 N resolved)
JUMP_MARGIN, JUMP_MAX = 1.1, 2.0
#: the push starts where phi_ref reaches this phase (not wherever the warm-up ended: there a 2.8 N push can be past
#: the smallest tolerated one, 2.4 N at 2.8 rad on the free boom); 1.2 rad, mid-step after the left heel strike,
#: near the largest tolerated push (the paper's 9.1 N at 1.1 rad; 6.7 N at 1.4 rad on the free boom)
PUSH_PHASE_RAD = 1.2


def _starts(sim: WalkSimulation, snap: dict, starts: int, spacing: int) -> list[dict]:
    """Snapshots of the unpushed walk from the warm-up's snapshot on, ``spacing`` strides apart."""
    sim.restore(snap)
    out = [snap]
    while len(out) < starts:
        sim.run(spacing * 2 * math.pi / sim.ctrl.omega_ref)
        if sim.fell:
            break
        out.append(sim.snapshot())
    return out


def _omegas(sim: WalkSimulation, cfg: Config, snap: dict, force_n: float, strides: int) -> list[float] | None:
    """omega_ref after each left heel strike of a fork from ``snap``, pushed by ``force_n`` from where phi_ref next
    reaches PUSH_PHASE_RAD (None: it fell)."""
    sim.restore(snap)
    sim.run(2 * math.pi / sim.ctrl.omega_ref + 0.5, stop_at_phase=PUSH_PHASE_RAD)
    first = len(sim.strikes)  # the left heel strikes after the push's start
    sim.push = Push.starting(sim.time, cfg.sweep.push_duration_s, force_n)
    sim.run((strides + 3) * 2 * math.pi / sim.ctrl.omega_ref)
    sim.push = NO_PUSH
    return None if sim.fell else [s.omega_after for s in sim.strikes[first:] if s.leg == "L"][:strides]


def fit_decay(d, floor: float, fitted: int = FITTED, skip: int = SKIP, at=None) -> tuple[float | None, list]:
    """exp of the slope of ln |d_k| over the strides k >= ``skip`` with |d_k| > ``floor`` (None: fewer than
    ``fitted`` of them), or over the strides ``at``; and the strides fitted."""
    d = np.abs(np.asarray(d, float))
    k = np.arange(d.size)
    use = (k >= skip) & (d > floor) if at is None else np.isin(k, at) & (d > 0)
    if use.sum() < (fitted if at is None else 2):
        return None, k[use].tolist()
    slope, _ = np.polyfit(k[use], np.log(d[use]), 1)
    return float(math.exp(slope)), k[use].tolist()


def predicted_decay(walker, gait, J: np.ndarray, decay: dict, duration_s: float, tolerance: float = 0.05) -> dict:
    """What the stride map predicts for the walk's measurement: from the fixed point (an aligned fork, ``walker``),
    the walk's push (``decay``: its force and phase of phi_ref), then omega_ref's deviation after each left heel
    strike, fitted as the walk's (same floor, strides, skip), twice: in the fork's own strides (the map itself,
    ``decay_per_stride``: what the walk is compared with) and by J^k from the first section after the push
    (``jacobian_decay_per_stride``). The two differ where the walk's push is beyond the map's linear range
    (``linear``; see the module docstring: on the spring boom at alpha 0.3, 0.823 and 0.763 against the walk's
    0.832 +- 0.003; with one walk 0.822, 0.761 and 0.837)."""
    if decay.get("decay_per_stride") is None:
        return {"decay_per_stride": None, "why": "no walk decay to compare with"}
    cond, tmpl, x_star = gait.cond, gait.tmpl, gait.x
    iw = cond.names.index("omega_ref")
    strides, floor, force = int(decay["strides"]), float(decay["floor_rad_s"]), float(decay["push_n"])
    sim = walker.sim
    snap = walker.apply(tmpl, x_star, cond)
    walker.start(snap, cond, tmpl.t_event, tmpl.phi_ref0, tmpl.step_s)
    walker.run_until(phase=float(decay["push_phase_rad"]))
    t0 = sim.time
    sim.push = Push.starting(t0, duration_s, force)
    dev, x0, k0 = [], None, None
    try:
        while len(dev) < strides:
            walker.run_until(n_events=1, leg="L")
            x, _, _ = walker.section()
            dev.append(float(x[iw] - x_star[iw]))
            if x0 is None and sim.time > t0 + duration_s:
                x0, k0 = x - x_star, len(dev) - 1
                sim.push = NO_PUSH
    finally:
        sim.push = NO_PUSH
    if x0 is None:
        return {"decay_per_stride": None, "why": "the push did not end within the strides"}
    lin, v = dev[:k0 + 1], x0.copy()
    while len(lin) < strides:
        v = J @ v
        lin.append(float(v[iw]))
    at = decay.get("fitted_at")
    rate, used = fit_decay(dev, floor, at=at)  # over the strides the walk's fit used
    jrate, _ = fit_decay(lin, floor, at=at)
    return {"decay_per_stride": rate, "fitted_at": used, "jacobian_decay_per_stride": jrate,
            "linear": None if rate is None or jrate is None else bool(abs(rate - jrate) <= tolerance),
            "linear_from_stride": k0, "deviation_rad_s": [abs(x) for x in dev],
            "jacobian_deviation_rad_s": [abs(x) for x in lin],
            "meaning": ("the stride map's prediction of walk_decay: the walk's push on the fixed point, then the aligned "
                        "fork's own strides (decay_per_stride) and J^k from the first section after the push "
                        "(jacobian_decay_per_stride); omega_ref's deviation fitted as the walk's. linear: the two "
                        "within the tolerance, i.e. the walk's push is inside the range where the multipliers "
                        "describe the map")}


def mean_decay(D, floor: float, fitted: int = FITTED, skip: int = SKIP) -> dict:
    """The decay of the mean deviation over the starts (rows of ``D``: one start's signed deviation after each
    left heel strike), fitted over the strides from ``skip`` on where it is above ``floor`` and above NOISE_MARGIN
    times its largest standard error, until it is below that for two strides in a row (one stride below is the
    zero crossing of an oscillating mode: the locked boom's at stride 5); the rate's standard error by the
    jackknife over the starts (the same strides fitted)."""
    D = np.asarray(D, float)
    m = D.shape[0]
    mean = D.mean(axis=0)
    sd = D.std(axis=0, ddof=1) if m > 1 else np.zeros(D.shape[1])  # one walk's spread about the mean
    se = sd / math.sqrt(m)
    floor = max(floor, NOISE_MARGIN * float(se.max()))
    below = np.abs(mean) <= floor
    end = next((k for k in range(skip, mean.size - 1) if below[k] and below[k + 1]), mean.size)
    rate, at = fit_decay(mean[:end], floor, fitted, skip)  # a later excursion above the floor is the mean's noise
    rate_se = None
    if rate is not None and m > 2:
        jack = np.array([fit_decay(np.delete(D, j, axis=0).mean(axis=0), 0.0, at=at)[0] for j in range(m)])
        rate_se = float(math.sqrt((m - 1) / m * np.sum((jack - jack.mean()) ** 2)))
    return {"rate": rate, "at": at, "floor": floor, "rate_se": rate_se, "mean": mean, "se": se,
            "spread": float(sd.max())}


def _pushed(sim: WalkSimulation, cfg: Config, snaps: list, base: list, force_n: float, strides: int):
    """Each start's signed deviation of omega_ref, pushed minus unpushed (rows), or None when a pushed walk fell."""
    rows = []
    for snap, om0 in zip(snaps, base):
        om1 = _omegas(sim, cfg, snap, force_n, strides)
        if om1 is None:
            return None
        n = min(len(om0), len(om1))
        rows.append(np.array(om1[:n]) - np.array(om0[:n]))
    n = min(r.size for r in rows)
    return np.array([r[:n] for r in rows])


def walk_decay(cfg: Config, weights: WeightFile, force_n: float, strides: int = STRIDES,
               fitted: int = FITTED, starts: int = STARTS, spacing: int = SPACING) -> dict:
    """The decay per stride of omega_ref's deviation after a push (from ``FIRST_PUSH`` times ``force_n``, N,
    forward) in the walk: the mean over ``starts`` points of the converged walk ``spacing`` strides apart."""
    if not (cfg.cpg.phase_reset and cfg.cpg.adaptation):
        return {"decay_per_stride": None, "why": "no frequency adaptation: omega_ref does not move"}
    snap = make_snapshot(cfg, weights)
    omega = float(snap["ctrl"].omega_ref)  # CPGController.get_state: a copy of its state buffer
    quantum = cfg.cpg.adaptation_gain * omega ** 2 / math.pi * sim_timestep(cfg)
    sim = WalkSimulation(cfg, weights)  # every fork restores its whole state from a snapshot
    snaps = _starts(sim, snap, starts, spacing)
    base = [_omegas(sim, cfg, s, 0.0, strides) for s in snaps]
    if any(b is None for b in base):
        return {"decay_per_stride": None, "why": "the unpushed walk fell"}
    force, D, first = FIRST_PUSH * force_n, None, None
    while force <= MAX_PUSH_N * (1 + 1e-9):
        D = _pushed(sim, cfg, snaps, base, force, strides)
        if D is None:
            if first is None:
                return {"decay_per_stride": None, "why": f"the walk fell after a push of {force:g} N"}
            break
        fit = mean_decay(D, FLOOR_QUANTA * quantum, fitted)
        if fit["rate"] is not None:
            result = _walk_result(fit, D, force, len(snaps), spacing, quantum)
            if result["resolved"]:
                return result
            first = first or result
        force = next_push(force, fit, fitted)
    if first is not None:  # none resolved: the smallest push fitted, its standard error says how well
        return first
    return {"decay_per_stride": None, "why": f"no push up to {MAX_PUSH_N:g} N kept omega_ref's mean deviation above "
            f"the floor for {fitted} strides",
            "deviation_rad_s": None if D is None else np.abs(D.mean(axis=0)).tolist()}


def next_push(force: float, fit: dict, fitted: int = FITTED) -> float:
    """The push after ``force`` (``fit``: its :func:`mean_decay`): scaled by what it lacked, the mean's deviation
    growing with the push and its standard error not (see ``JUMP_MARGIN``); the last push tried is MAX_PUSH_N."""
    if fit["rate"] is not None and fit["rate_se"]:
        need = NOISE_MARGIN * fit["rate_se"] / RESOLVED  # the rate's error shrinks as 1 / push
    else:
        d = np.sort(np.abs(np.asarray(fit["mean"], float)[SKIP:]))[::-1]
        need = fit["floor"] / d[fitted - 1] if d.size >= fitted and d[fitted - 1] > 0 else JUMP_MAX
    nxt = force * min(max(need * JUMP_MARGIN, PUSH_STEP), JUMP_MAX)
    return min(nxt, MAX_PUSH_N) if force < MAX_PUSH_N * (1 - 1e-9) else nxt


def _walk_result(fit: dict, D: np.ndarray, force: float, starts: int, spacing: int, quantum: float) -> dict:
    """walk_decay's content for one push (``fit``: :func:`mean_decay` of the starts' deviations ``D``)."""
    return {"decay_per_stride": fit["rate"], "decay_se": fit["rate_se"],
            "resolved": fit["rate_se"] is not None and NOISE_MARGIN * fit["rate_se"] <= RESOLVED,
            "strides": int(D.shape[1]),
            "fitted_strides": len(fit["at"]), "fitted_at": fit["at"], "push_n": force,
            "push_phase_rad": PUSH_PHASE_RAD, "starts": starts, "start_spacing_strides": spacing,
            "omega_quantum_rad_s": quantum, "noise_rad_s": float(fit["se"].max()),
            "spread_rad_s": fit["spread"], "floor_rad_s": fit["floor"],
            "deviation_rad_s": np.abs(fit["mean"]).tolist(), "deviation_se_rad_s": fit["se"].tolist(),
            "single_walk_deviation_rad_s": np.abs(D[0]).tolist(),
            "meaning": ("|omega_ref deviation| after each left heel strike of the plain walk, pushed minus unpushed, "
                        f"averaged over {starts} starts {spacing} strides apart along the converged walk (one walk's "
                        "deviation carries the grid's noise, amplified by the slow mode: spread_rad_s); the decay is "
                        "exp of the slope of its log over the strides where it is above "
                        f"{FLOOR_QUANTA:g} quanta of omega_ref and {NOISE_MARGIN:g} of the mean's largest standard "
                        "error (noise_rad_s); decay_se: the jackknife's over the starts; the push is the smallest "
                        f"(from {FIRST_PUSH:g} of the given force, each next one scaled by what the last lacked) whose rate is known to "
                        f"{RESOLVED / NOISE_MARGIN:g} (resolved)")}


def agreement(max_abs: float | None, decay: dict, tolerance: float = 0.05, predicted: dict | None = None) -> dict:
    """Does the stride map describe the walk's decay? With ``predicted`` (:func:`predicted_decay`): the walk's
    fitted rate against the stride map's prediction of that same fit (``difference``, flagged above ``tolerance``;
    ``jacobian_difference``: against J^k's, and ``linear``: whether J^k and the map agree at the walk's push);
    ``max_abs_difference``: against max |lambda| itself (the same only for one real, well separated multiplier).
    With the walk's standard error (``decay_se``, the mean over starts): ``walk_decay_se``, ``difference_in_se`` and
    ``resolved`` (NOISE_MARGIN standard errors within the tolerance: a difference of the tolerance would be seen)."""
    rate = decay.get("decay_per_stride")
    out = {"difference": None, "agrees": None, "tolerance": tolerance,
           "max_abs_difference": None if max_abs is None or rate is None else abs(max_abs - rate)}
    ref = max_abs if predicted is None else predicted.get("decay_per_stride")
    if ref is None or rate is None:
        return out
    diff = abs(ref - rate)
    out.update(difference=diff, agrees=bool(diff <= tolerance),
               compared_with="the stride map's prediction of the fit" if predicted is not None else "max |lambda|")
    se = decay.get("decay_se")
    if se is not None:  # the walk's rate is a mean over starts: how well it is known, and the difference in its units
        out.update(walk_decay_se=se, difference_in_se=diff / se if se > 0 else None,
                   resolved=bool(NOISE_MARGIN * se <= tolerance))
    if predicted is not None and predicted.get("jacobian_decay_per_stride") is not None:
        out.update(jacobian_difference=abs(predicted["jacobian_decay_per_stride"] - rate),
                   linear=predicted.get("linear"))
    return out
