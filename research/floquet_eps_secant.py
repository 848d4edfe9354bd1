"""Issue 28 item 5: the dominant multiplier of the stride map from central differences with eps from 1e-6 to 1e-2
(relative to max(|x_i|, 1)) on the same fixed point: within one alignment branch (small eps) against a secant over
several (large eps)."""

import sys

import numpy as np

from bipedcli.experiments.stability import numerics as fq
from research.floquet_common import gait_and_jacobian, setup

config = sys.argv[1] if len(sys.argv) > 1 else "spring_boom.yaml"
sets = sys.argv[2:] or ["cpg.reset_offset_rad=0.3"]
cfg, w, acfg = setup(config, sets)
local, g, J = gait_and_jacobian(cfg, w, acfg)
for eps in (1e-6, 1e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2):
    h = fq.steps(g.x, eps, g.scale)
    m = g.x.size
    Je = np.empty((m, m))
    for i in range(m):
        e = np.zeros(m)
        e[i] = h[i]
        Je[:, i] = (local.stride(g.tmpl, g.x + e, g.cond) - local.stride(g.tmpl, g.x - e, g.cond)) / (2 * h[i])
    ev = sorted(abs(np.linalg.eigvals(Je)))[::-1]
    print(f"eps={eps:g}: |lambda| {' '.join(f'{x:.4f}' for x in ev[:4])}")
