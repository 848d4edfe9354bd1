"""Floquet multipliers of the stride map (biped analyze floquet): floquet.json's content and floquet.png."""

from __future__ import annotations

import math
import time

import numpy as np

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.stability import numerics as fq
from bipedcli.experiments.stability.decay import agreement, predicted_decay
from bipedcli.experiments.stability.forks import (
    Payload,
    Runner,
    task_points,
    task_strides,
    task_walk_decay,
)
from bipedcli.experiments.stability.gaits import Gait, converged_gaits, gait_numbers
from bipedcli.experiments.stability.options import (
    CONDITIONS,
    TWO_PI,
    AnalyzeConfig,
    Condition,
)
from bipedcli.experiments.stability.walker import Fell, Walker
from bipedcli.graphics.plots import outside_legend, plt, to_png
from bipedcli.infra.errors import BipedError
from bipedcli.robot.model import sim_timestep
from bipedcli.settings.config import Config

# =========================================================================== Floquet multipliers
FLOQUET_FILES = ["floquet.json", "floquet.png", "config.yaml"]
SECTION_TEXT = ("the closed loop's state (robot and CPG) a fixed delay after each left heel strike "
                "(analyze.section_delay_s; after the reset map), to the same one stride later")


DOMINANT_MEANING = ("the share of each coordinate in an eigenvector (dominant: the mode's shape; excited_by: the "
                    "left eigenvector, which perturbations excite it), each coordinate in units of its peak-to-peak "
                    "range over the gait cycle (at least 1% of max(|x_i|, 1))")


def _condition_result(g: Gait, J1: np.ndarray, J2: np.ndarray | None, check: dict, ptp: np.ndarray) -> dict:
    """A condition's multipliers and modes (``J2``: the Jacobian at eps2, None when not checked)."""
    w1, V1 = fq.eig_sorted(J1, g.scale)
    w2 = fq.eig_sorted(J2, g.scale)[0] if J2 is not None else np.array([])
    m1 = float(np.max(np.abs(w1)))
    m2 = float(np.max(np.abs(w2))) if w2.size else None
    names = g.cond.names
    cyc = np.maximum(ptp, 0.01 * g.scale)
    _, V = fq.eig_sorted(J1, cyc)
    wl, U = fq.eig_sorted(J1.T, 1.0 / cyc)
    left = {}
    for k in range(len(wl)):  # pair each multiplier with its left eigenvector (the nearest one not yet taken)
        free = [j for j in range(len(wl)) if j not in left.values()]
        left[k] = min(free, key=lambda j: abs(wl[j] - w1[k]))
    modes = [{"multiplier_re": float(w.real), "multiplier_im": float(w.imag), "abs": float(abs(w)),
              "dominant": fq.dominant(V[:, k], names, 3, cyc),
              "excited_by": fq.dominant(U[:, left[k]], names, 3, 1.0 / cyc)} for k, w in enumerate(w1)]
    return {
        "state_names": names,
        "left_out": g.cond.left_out,
        "phase_reset": g.cond.phase_reset, "adaptation": g.cond.adaptation,
        "fixed_point": [float(v) for v in g.x], "newton": g.newton,
        "multipliers_re": [float(w.real) for w in w1], "multipliers_im": [float(w.imag) for w in w1],
        "max_abs": m1, "max_abs_eps2": m2, "eps_rel_diff": None if m2 is None else abs(m1 - m2) / max(m1, 1e-300),
        "multipliers_abs_eps2": [float(abs(w)) for w in w2],
        "stable": bool(m1 < 1.0 and (m2 is None or m2 < 1.0)),
        "selfcheck_rel_error": check["rel_error"], "selfcheck": check,
        "eigenvectors": modes,
    }


def _no_result(cfg: Config, name: str, why: str, walking: bool) -> dict:
    """A condition without multipliers (no periodic gait, or a failed self-check), and why: claims nothing."""
    c = Condition.of(name, cfg)
    return {"state_names": c.names, "left_out": c.left_out, "walking": walking, "error": why, "stable": False,
            "max_abs": None, "max_abs_eps2": None, "selfcheck_rel_error": None, "multipliers_re": [],
            "multipliers_im": [], "multipliers_abs_eps2": [], "eigenvectors": []}


def _steps(acfg: AnalyzeConfig) -> tuple[float, ...]:
    return (acfg.eps, acfg.eps_second) if acfg.check_eps2 else (acfg.eps,)


def _jacobian_tasks(runner: Runner, g: Gait, acfg: AnalyzeConfig) -> tuple[list, int, list]:
    """The tasks of the central differences of both steps (eps, eps2; eps alone without ``check_eps2``) of one
    gait's stride map, in batches (for ``Runner.map``)."""

    pts = []
    for eps in _steps(acfg):
        h = fq.steps(g.x, eps, g.scale)
        for i in range(g.x.size):
            e = np.zeros(g.x.size)
            e[i] = h[i]
            pts += [g.x + e, g.x - e]
    n = max(1, min(len(pts), 2 * runner.parallel))
    return pts, n, [(task_points, g.tmpl.__dict__, g.cond, [list(map(float, x)) for x in pts[i::n]])
                    for i in range(n)]


def _jacobians(g: Gait, acfg: AnalyzeConfig, pts: list, n: int, results: list) -> list[np.ndarray]:
    """The Jacobians (eps, and eps2 with ``check_eps2``) from the results of :func:`_jacobian_tasks`."""

    ys: list = [None] * len(pts)
    for i, r in enumerate(results):
        for j, y in enumerate(r):
            ys[i + j * n] = np.asarray(y, float)
    m = g.x.size
    Js = []
    for k, eps in enumerate(_steps(acfg)):
        h = fq.steps(g.x, eps, g.scale)
        J = np.empty((m, m))
        for i in range(m):
            J[:, i] = (ys[2 * (k * m + i)] - ys[2 * (k * m + i) + 1]) / (2 * h[i])
        Js.append(J)
    return Js


def _failed_check(g: Gait, err, acfg: AnalyzeConfig) -> str:
    """Why a condition whose self-check failed claims no multipliers (and whether Newton converged)."""
    why = (f"the self-check failed (relative error {err:.3g}, more than analyze.selfcheck_max_error = "
           f"{acfg.selfcheck_max_error:g}): the Jacobian at eps = {acfg.eps:g} does not predict the stride map; no "
           "multipliers are claimed (try another --eps)")
    if not g.newton.get("converged", True):
        why += (f"; and the fixed point did not converge (Newton's residual {g.newton['residual']:.2g}, "
                f"analyze.newton_tol = {acfg.newton_tol:g}): the stride map is not smooth at this eps, or the gait "
                "not period-one")
    return why


def _selfcheck(g: Gait, J: np.ndarray, dx: np.ndarray, strides, acfg: AnalyzeConfig) -> dict:
    """The self-check: the strides simulated from x* + dx (``strides``: their sections, or ``Fell``) against J's
    prediction."""
    if isinstance(strides, Fell):
        sim = np.full(g.x.size, np.nan)
    else:
        sim = np.asarray(strides[-1], float) - g.x
    pred = fq.predict(J, dx, acfg.selfcheck_strides)
    return {"strides": acfg.selfcheck_strides, "size": acfg.selfcheck_size, "seed": acfg.seed,
            "rel_error": fq.relative_error(sim, pred, g.scale),
            "dx_norm": float(np.linalg.norm(dx / g.scale)), "sim_norm": float(np.linalg.norm(sim / g.scale)),
            "pred_norm": float(np.linalg.norm(pred / g.scale))}


def _claimed(cfg: Config, name: str, res: dict, acfg: AnalyzeConfig) -> dict:
    """A condition's multipliers, or none claimed when those at eps and eps2 disagree (a map rough at those
    scales can pass the self-check at one eps by chance: the 7-link with a chattering toe did)."""
    d = res.get("eps_rel_diff")
    if d is None or d <= acfg.eps_max_rel_diff:
        return res
    why = (f"the multipliers at eps = {acfg.eps:g} and eps2 = {acfg.eps_second:g} disagree (max |lambda| "
           f"{res['max_abs']:.3g} against {res['max_abs_eps2']:.3g}: {d:.0%} apart, more than "
           f"analyze.eps_max_rel_diff = {acfg.eps_max_rel_diff:g}): the stride map is not smooth at these scales; "
           "no multipliers are claimed")
    out = _no_result(cfg, name, why, walking=True)
    out.update(selfcheck_rel_error=res["selfcheck_rel_error"], rejected_max_abs=res["max_abs"],
               rejected_max_abs_eps2=res["max_abs_eps2"])
    return out


def _check_against_walk(cfg: Config, decay, out: dict, local: Walker, gait: Gait | None,
                        J: np.ndarray | None) -> None:
    """The phase-resetting condition's stride map against the decay of a small push in the plain walk
    (``decay.walk_decay``): ``walk_decay``, the stride map's prediction of that measurement (its forks' own strides
    after the same push, and J^k's beside: ``walk_decay_predicted``, ``decay.predicted_decay``) and
    ``walk_agreement`` (the report flags a difference above 0.05, and a push beyond the map's linear range)."""
    c = out.get("phase_reset")
    if not c or not c.get("walking") or cfg.cpg.anneal or not cfg.cpg.adaptation:
        return
    c["walk_decay"] = decay.result()  # decay.walk_decay, run on the pool beside the fixed points
    pred = None
    if gait is not None and J is not None and c.get("max_abs") is not None:
        try:
            pred = predicted_decay(local, gait, J, c["walk_decay"], cfg.sweep.push_duration_s)
        except Fell as exc:
            pred = {"decay_per_stride": None, "why": str(exc)}
        c["walk_decay_predicted"] = pred
        if pred.get("decay_per_stride") is None:
            pred = None
    c["walk_agreement"] = agreement(c.get("max_abs"), c["walk_decay"], predicted=pred)


def floquet_analysis(cfg: Config, weights: WeightFile, acfg: AnalyzeConfig | None = None, executor=None,
                     workers: int | None = None, echo=None) -> dict:
    """Both conditions' fixed points, multipliers at eps and eps2, self-checks: floquet.json's content."""

    acfg = acfg or AnalyzeConfig()
    say = echo or (lambda s: None)
    t0 = time.perf_counter()
    timing = {}
    local = Walker(cfg, weights, acfg)
    with Runner(Payload.of(cfg, weights, acfg), executor, workers) as runner:
        # the walk check: independent of the map
        decay = runner.submit(task_walk_decay, acfg.prc_default_force_n, acfg.walk_check_starts)
        gaits = converged_gaits(cfg, weights, acfg, runner, local)
        timing["fixed_points_s"] = time.perf_counter() - t0
        say(f"fixed    points in {timing['fixed_points_s']:.1f} s")
        # one batch: both Jacobians (eps, eps2) of both conditions, and the self-checks
        t1 = time.perf_counter()
        rng = np.random.default_rng(acfg.seed)
        failed = {k: v for k, v in gaits.items() if isinstance(v, str)}
        gaits = {k: v for k, v in gaits.items() if not isinstance(v, str)}
        batches = {name: _jacobian_tasks(runner, g, acfg) for name, g in gaits.items()}
        dxs = {name: acfg.selfcheck_size * g.scale * rng.standard_normal(g.x.size) for name, g in gaits.items()}
        tasks = [t for pts, n, ts in batches.values() for t in ts]
        tasks += [(task_strides, g.tmpl.__dict__, g.cond, list(map(float, g.x + dxs[name])), acfg.selfcheck_strides)
                  for name, g in gaits.items()]
        results = iter(runner.map(tasks, catch=(Fell,)))  # the Jacobians' batches, then the self-checks
        batches = {name: (pts, n, [next(results) for _ in ts]) for name, (pts, n, ts) in batches.items()}
        checks = {name: (dxs[name], next(results)) for name in gaits}
        out, used = {}, {}  # used: each condition's gait and Jacobian
        for name, why in failed.items():
            out[name] = _no_result(cfg, name, why, walking=False)
        for name, g in gaits.items():
            Js = _jacobians(g, acfg, *batches[name])
            if not all(np.all(np.isfinite(J)) for J in Js):
                raise BipedError(f"{name}: a stride from the perturbed fixed point fell (eps = {acfg.eps:g}, "
                                 f"{acfg.eps_second:g}): no Jacobian; try a smaller --eps")
            check = _selfcheck(g, Js[0], *checks[name], acfg)
            err = check["rel_error"]
            if err is None or not math.isfinite(err) or err > acfg.selfcheck_max_error:
                out[name] = _no_result(cfg, name, _failed_check(g, err, acfg), walking=True)
                out[name]["selfcheck_rel_error"] = err
                continue
            numbers, ptp = gait_numbers(local, g)
            out[name] = _claimed(cfg, name, _condition_result(g, Js[0], Js[1] if len(Js) > 1 else None, check, ptp),
                                 acfg)
            if out[name]["max_abs"] is None:
                continue
            used[name] = (g, Js[0])
            out[name]["gait"] = numbers
            out[name]["walking"] = True
            if g.cond.note:
                out[name]["note"] = g.cond.note
        out = {k: out[k] for k in CONDITIONS if k in out}
        if all(c.get("max_abs") is None for c in out.values()):
            raise BipedError("no condition gave multipliers: " + "; ".join(f"{k}: {c['error']}" for k, c in out.items()))
        _check_against_walk(cfg, decay, out, local, *used.get("phase_reset", (None, None)))
        timing["jacobians_and_checks_s"] = time.perf_counter() - t1
    timing["total_s"] = time.perf_counter() - t0
    return {
        "conditions": out,
        "section": SECTION_TEXT,
        "map": ("forks of one WalkSimulation (bit-exact snapshots); every touchdown met half a step before a grid "
                "point (the step before it shortened), so that the map is smooth"),
        "eps": acfg.eps, "eps2": acfg.eps_second if acfg.check_eps2 else None,
        "eps_meaning": "central differences with step eps * max(|x_i|, 1) per coordinate",
        "eigenvector_meaning": DOMINANT_MEANING,
        "selfcheck_meaning": (f"|sim - J^{acfg.selfcheck_strides} dx| / |sim| for a random dx of size "
                              f"{acfg.selfcheck_size:g} * max(|x_i|, 1), simulated in one fork"),
        "unaligned_touchdowns": local.unaligned,
        "unaligned_contacts": local.unaligned_contacts,
        "settings": acfg.model_dump(),
        "timestep_s": sim_timestep(cfg),
        "wall_time_s": timing["total_s"], "timing": timing,
        "workers": "executor" if executor is not None else runner.workers,
    }


# =========================================================================== figures
def floquet_figure(result: dict) -> bytes:
    """Multipliers in the unit circle (both conditions) and |lambda| sorted, for eps and eps2."""

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.8))
    th = np.linspace(0, TWO_PI, 400)
    a = ax[0]
    a.plot(np.cos(th), np.sin(th), "k-", lw=0.8)
    a.axhline(0, color="0.8", lw=0.6)
    a.axvline(0, color="0.8", lw=0.6)
    style = {"phase_reset": dict(marker="o", color="tab:blue", mfc="none", ms=8, ls=""),
             "no_phase_reset": dict(marker="x", color="tab:red", ms=8, ls="")}
    # a condition without multipliers (its self-check failed, or it fell) is named in the legend, not drawn
    claimed = {name: c for name, c in result["conditions"].items() if c.get("max_abs") is not None}
    for name, c in result["conditions"].items():
        label = (f"{name.replace('_', ' ')}: max |lambda| = {c['max_abs']:.3f}" if name in claimed
                 else f"{name.replace('_', ' ')}: no multipliers")
        a.plot(c["multipliers_re"] if name in claimed else [], c["multipliers_im"] if name in claimed else [],
               label=label, **style[name])
    a.set_aspect("equal")
    a.set_xlim(-1.15, 1.15)
    a.set_ylim(-1.15, 1.15)
    a.set_xlabel("Re lambda")
    a.set_ylabel("Im lambda")
    a.set_title("Floquet multipliers of the stride map")
    outside_legend(a)
    a = ax[1]
    for name, c in claimed.items():
        m1 = np.sort(np.hypot(c["multipliers_re"], c["multipliers_im"]))[::-1]
        m2 = np.sort(np.asarray(c["multipliers_abs_eps2"]))[::-1]
        k = np.arange(1, m1.size + 1)
        a.semilogy(k, np.maximum(m1, 1e-12), color=style[name]["color"], marker=style[name]["marker"],
                   mfc="none", ls="-", lw=0.8, label=f"{name.replace('_', ' ')}, eps = {result['eps']:g}")
        if m2.size:  # the check at eps2 (not made in reproduce --quick)
            a.semilogy(k, np.maximum(m2, 1e-12), color=style[name]["color"], marker=".", ls=":", lw=0.8,
                       label=f"{name.replace('_', ' ')}, eps = {result['eps2']:g}")
    a.axhline(1.0, color="k", lw=0.8)
    a.set_ylim(1e-8, 2)
    a.set_xlabel("multiplier, by decreasing |lambda|")
    a.set_ylabel("|lambda|")
    a.set_title("|lambda| for both finite-difference steps" if result.get("eps2") else "|lambda| (eps2 not checked)")
    if claimed:
        outside_legend(a)
    fig.tight_layout()
    return to_png(fig)
