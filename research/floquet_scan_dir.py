"""Issue 28 item 5: the stride map along the deviation delta = x_k - x* that a pushed continuous fork has at its
k-th section (not the eigenvector): P(x* + l delta) for l in [-1, 1], its omega_ref against J's line, and the
component of delta along the dominant eigenvector and off it."""

import sys

import numpy as np

from bipedcli.experiments.stability.decay import PUSH_PHASE_RAD
from research.floquet_common import gait_and_jacobian, pushed_fork_omegas, setup

force, kk, N = float(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
config = sys.argv[4] if len(sys.argv) > 4 else "spring_boom.yaml"
sets = sys.argv[5:] or ["cpg.reset_offset_rad=0.3"]
cfg, w, acfg = setup(config, sets)
local, g, J = gait_and_jacobian(cfg, w, acfg)
xs, iw = pushed_fork_omegas(local, g, force, PUSH_PHASE_RAD, cfg.sweep.push_duration_s, kk + 1)
delta = xs[kk]
ev, V = np.linalg.eig(J)
coef = np.linalg.solve(V, delta)
order = np.argsort(-abs(ev))
print("delta in eigenmodes (|lambda|, |coef * v_omega|, |coef| * |v| scaled):")
for j in order[:6]:
    print(f"  {abs(ev[j]):.4f}  {abs(coef[j] * V[iw, j]):.3e}  {abs(coef[j]) * np.linalg.norm(V[:, j] / g.scale):.3e}")
L = np.linspace(-1, 1, N)
ys = np.array([local.stride(g.tmpl, g.x + l * delta, g.cond) - g.x for l in L])
lin = np.array([l * (J @ delta) for l in L])
for l, y, yl in zip(L, ys, lin):
    print(f"l={l:+.3f} omega {y[iw]:+.5e} J-line {yl[iw]:+.5e} diff {y[iw] - yl[iw]:+.3e} "
          f"max scaled diff {np.max(np.abs(y - yl) / g.scale):.2e} at {g.cond.names[int(np.argmax(np.abs(y - yl) / g.scale))]}")
