"""The converged gaits of both conditions and their fixed points of the stride map."""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from bipedcli.core.weights import WeightFile
from bipedcli.experiments.stability import numerics as fq
from bipedcli.experiments.stability.forks import Payload, Runner
from bipedcli.experiments.stability.options import AnalyzeConfig, Condition
from bipedcli.experiments.stability.walker import Fell, Template, Walker, first_template
from bipedcli.experiments.sweep import make_snapshot
from bipedcli.settings.config import Config
from bipedcli.sim.records import WITH_RESET, WITHOUT_RESET


# =========================================================================== the gaits and their maps
@dataclass
class Gait:
    """A fixed point of one condition's stride map: template, coordinates, the Newton record."""

    cond: Condition
    tmpl: Template
    x: np.ndarray
    scale: np.ndarray
    newton: dict


FAR_START = 0.05  # a Newton start this far from its image: the walk was not on a period-one gait


def _fixed(runner: Runner, local: Walker, tmpl: Template, cond: Condition, x0: np.ndarray,
           acfg: AnalyzeConfig) -> tuple[np.ndarray, np.ndarray, dict]:

    scale = np.maximum(np.abs(x0), 1.0)
    fp = fq.fixed_point(None, x0, method="newton", eps=acfg.eps, tol=acfg.newton_tol, max_iter=acfg.newton_max_iter,
                        scale=scale, map_many=lambda xs: runner.points(tmpl, cond, list(xs), local))
    if not np.isfinite(fp.residual):
        raise Fell(f"{cond.name}: the gait does not walk a stride under this condition (it falls or stops)")
    rec = {"iterations": fp.iterations, "evaluations": fp.evaluations, "residual": fp.residual,
           "converged": fp.converged, "residual_history": fp.history}
    if fp.history and fp.history[0] > FAR_START:
        rec["warning"] = (f"the start was far from a period-one gait (residual {fp.history[0]:.2g}): the walk may "
                          "follow another pattern (e.g. a gait that repeats over several strides) than the fixed "
                          "point found")
    return fp.x, scale, rec


#: the fixed points last found in this process, by their inputs: ``biped reproduce`` finds them once for the
#: Floquet analysis and the PRC (the search is deterministic, so a copy is what a new search would give)
_FOUND: dict[str, dict] = {}


def converged_gaits(cfg: Config, weights: WeightFile, acfg: AnalyzeConfig, runner: Runner,
                    local: Walker) -> dict[str, "Gait | str"]:
    """:func:`find_gaits`, or a copy of what it found last for the same config, weights and analysis settings."""
    key = Payload.of(cfg, weights, acfg).key  # the workers' cache key (jobs.payload_key)
    if key not in _FOUND:
        found = find_gaits(cfg, weights, acfg, runner, local)
        _FOUND.clear()
        _FOUND[key] = found
    return copy.deepcopy(_FOUND[key])


def find_gaits(cfg: Config, weights: WeightFile, acfg: AnalyzeConfig, runner: Runner,
               local: Walker) -> dict[str, "Gait | str"]:
    """The fixed points of both conditions (or, for a condition without a walking gait, why not).

    "phase_reset": the warm-up walk (``sweep.make_snapshot``, with phase resetting and adaptation
    on), on to a left heel strike, Newton on the map. "no_phase_reset": the same gait with both
    switched off (omega_ref frozen), Newton again (at once, usually: at the adapted gait the reset
    does nothing) -- unless the config walks without phase resetting (``cpg.phase_reset: false``,
    ``biped walk --no-phase-reset``): then from that walk's own warm-up, at its own frequency.
    """

    pr, nr = Condition.of(WITH_RESET, cfg), Condition.of(WITHOUT_RESET, cfg)
    own_nr = not cfg.cpg.phase_reset
    cfg_pr = cfg
    if own_nr or (not cfg.cpg.adaptation and not cfg.cpg.anneal):
        cfg_pr = cfg.model_copy(deep=True)
        cfg_pr.cpg.phase_reset = cfg_pr.cpg.adaptation = True
    out: dict = {}
    t_pr = None
    try:
        tm = first_template(local, make_snapshot(cfg_pr, weights), pr)
        x_pr, s_pr, rec_pr = _fixed(runner, local, tm, pr, tm.x, acfg)
        t_pr = Template(local.apply(tm, x_pr, pr), x_pr, pr.name, tm.t_event, None, tm.step_s)
        out[pr.name] = Gait(pr, t_pr, x_pr, s_pr, rec_pr)
    except Fell as exc:
        out[pr.name] = str(exc)
    try:
        if own_nr:
            t_start = first_template(local, make_snapshot(cfg, weights), nr)
        elif t_pr is not None:
            t_start = t_pr
        else:
            raise Fell("no_phase_reset: no phase-resetting gait to start from")
        local.start(t_start.snap, nr, t_start.t_event, t_start.phi_ref0)
        ref0 = local.ref0
        x0_nr = local.vector(nr)
        t0_nr = Template(t_start.snap, x0_nr, nr.name, t_start.t_event, ref0, t_start.step_s)
        x_nr, s_nr, rec_nr = _fixed(runner, local, t0_nr, nr, x0_nr, acfg)
        rec_nr["from"] = "the config's own walk (cpg.phase_reset off)" if own_nr else "the phase-resetting fixed point"
        t_nr = Template(local.apply(t0_nr, x_nr, nr), x_nr, nr.name, t_start.t_event, ref0, t_start.step_s)
        out[nr.name] = Gait(nr, t_nr, x_nr, s_nr, rec_nr)
    except Fell as exc:
        out[nr.name] = str(exc)
    return out


def gait_numbers(local: Walker, g: Gait) -> tuple[dict, np.ndarray]:
    """Step period, stride length and speed of a fixed point, and each coordinate's peak-to-peak
    range over a stride (sampled every 5 ms of two strides of one fork)."""
    snap = local.apply(g.tmpl, g.x, g.cond)
    local.start(snap, g.cond, g.tmpl.t_event, g.tmpl.phi_ref0, g.tmpl.step_s)
    vs = [local.vector()]
    while len(local.events) < 3 or local.events[-1].leg != "L":
        local.run_until(t_end=local.sim.time + 0.005)
        vs.append(local.vector())
    ev = local.events
    lefts = [e for e in ev if e.leg == "L"]
    a, b = lefts[-2], lefts[-1]
    steps = [e.step_s for e in ev if e.step_s is not None]
    v = np.array(vs)
    ptp = v.max(axis=0) - v.min(axis=0)
    return ({"step_period_s": float(np.mean(steps)), "stride_time_s": b.time_s - a.time_s,
             "stride_length_m": b.x_m - a.x_m, "speed_m_s": (b.x_m - a.x_m) / (b.time_s - a.time_s),
             "omega_ref_rad_s": float(local.sim.ctrl.omega_ref)}, ptp)
