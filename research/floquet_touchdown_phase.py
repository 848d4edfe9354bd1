"""Issue 28 item 5, hypothesis (b): the forks meet every touchdown half a step before a grid point; the plain walk
meets them at every phase of the step. The dominant multiplier when the forks meet them at another phase (the
walker's DETECTION_LAG_STEPS: touchdown at lag - 1 of a step before the grid point), and the average over phases."""

import sys

import numpy as np

import bipedcli.experiments.stability.walker as walker_mod
from bipedcli.experiments.stability import numerics as fq
from bipedcli.experiments.stability.forks import Payload, Runner
from bipedcli.experiments.stability.gaits import find_gaits
from bipedcli.experiments.stability.walker import Walker
from research.floquet_common import setup

config = sys.argv[1] if len(sys.argv) > 1 else "spring_boom.yaml"
sets = sys.argv[2:] or ["cpg.reset_offset_rad=0.3"]
cfg, w, acfg = setup(config, sets)
Js = []
LAGS = [float(a) for a in __import__("os").environ.get("LAGS", "1.1,1.3,1.5,1.7,1.9").split(",")]
for lag in LAGS:
    walker_mod.DETECTION_LAG_STEPS = lag
    local = Walker(cfg, w, acfg)
    if __import__("os").environ.get("MANY_POINTS"):  # align every contact crossing, lift-offs too (as for soles)
        local.many_points = True

    class _R(Runner):  # every stride on this process's walker (the module constant patched here)
        def points(self, tmpl, cond, xs, local_=None):
            return [local.stride(tmpl, np.asarray(x, float), cond) for x in xs]

    with _R(Payload.of(cfg, w, acfg), None, 1) as runner:
        g = find_gaits(cfg, w, acfg, runner, local)["phase_reset"]
    h = fq.steps(g.x, acfg.eps, g.scale)
    m = g.x.size
    J = np.empty((m, m))
    for i in range(m):
        e = np.zeros(m)
        e[i] = h[i]
        J[:, i] = (local.stride(g.tmpl, g.x + e, g.cond) - local.stride(g.tmpl, g.x - e, g.cond)) / (2 * h[i])
    Js.append(J)
    ev = sorted(abs(np.linalg.eigvals(J)))[::-1]
    print(f"touchdown {lag - 1:.2f} step before the grid point: |lambda| {' '.join(f'{x:.4f}' for x in ev[:3])} "
          f"omega_ref* {g.x[g.cond.names.index('omega_ref')]:.5f} unaligned {local.unaligned} "
          f"unaligned contacts {local.unaligned_contacts}", flush=True)
ev = sorted(abs(np.linalg.eigvals(np.mean(Js, axis=0))))[::-1]
print("J averaged over the phases: |lambda|", " ".join(f"{x:.4f}" for x in ev[:3]))
