"""Shared set-up of the floquet/walk disagreement scripts (issue 28 item 5): config, weights, the phase-resetting
fixed point of the stride map and its Jacobian, cached under /tmp/floquet/cache."""

from __future__ import annotations

import hashlib
import math
import pickle
from pathlib import Path

import numpy as np

from bipedcli.experiments.stability import numerics as fq
from bipedcli.experiments.stability.forks import Payload, Runner
from bipedcli.experiments.stability.gaits import find_gaits
from bipedcli.experiments.stability.options import AnalyzeConfig
from bipedcli.experiments.stability.walker import Walker
from bipedcli.runs.stages import weights_and_inputs
from bipedcli.settings.config import load_config

CACHE = Path("/tmp/floquet/cache")


def setup(config: str | None, sets: list[str]):
    cfg = load_config(config, sets)
    w, _ = weights_and_inputs(None, cfg)
    return cfg, w, AnalyzeConfig()


def gait_and_jacobian(cfg, w, acfg):
    key = hashlib.sha256((cfg.model_dump_json() + acfg.model_dump_json()).encode()).hexdigest()[:16]
    CACHE.mkdir(parents=True, exist_ok=True)
    f = CACHE / f"{key}.pkl"
    local = Walker(cfg, w, acfg)
    if f.exists():
        g, J = pickle.loads(f.read_bytes())
        return local, g, J
    with Runner(Payload.of(cfg, w, acfg), None, 1) as runner:
        g = find_gaits(cfg, w, acfg, runner, local)["phase_reset"]
        h = fq.steps(g.x, acfg.eps, g.scale)
        m = g.x.size
        J = np.empty((m, m))
        for i in range(m):
            e = np.zeros(m)
            e[i] = h[i]
            yp, ym = runner.points(g.tmpl, g.cond, [g.x + e, g.x - e], None)
            J[:, i] = (yp - ym) / (2 * h[i])
    f.write_bytes(pickle.dumps((g, J)))
    return local, g, J


def pushed_fork_omegas(local, g, force, phase, duration, n):
    """omega_ref deviation at the section after each left strike of an aligned fork pushed from the fixed point."""
    cond, tmpl = g.cond, g.tmpl
    iw = cond.names.index("omega_ref")
    sim = local.sim
    snap = local.apply(tmpl, g.x, cond)
    local.start(snap, cond, tmpl.t_event, tmpl.phi_ref0, tmpl.step_s)
    local.run_until(phase=phase)
    t0 = sim.time
    sim.push = (t0, t0 + duration, force)
    xs = []
    try:
        for _ in range(n):
            local.run_until(n_events=1, leg="L")
            x, _, _ = local.section()
            xs.append(x - g.x)
            if sim.time > t0 + duration:
                sim.push = (0.0, 0.0, 0.0)
    finally:
        sim.push = (0.0, 0.0, 0.0)
    return np.array(xs), iw


def ratios(d):
    d = np.abs(np.asarray(d))
    return [f"{b / a:.3f}" if a > 0 else "-" for a, b in zip(d, d[1:])]
