"""Issue 28 item 5: the stride map along its dominant eigenvector over omega_ref deviations s in [-S, S]: the
secant y/s, the local slope between neighbours, and where it jumps. Usage: floquet_scan_wide S N [config sets...]"""

import sys

import numpy as np

from research.floquet_common import gait_and_jacobian, setup

S, N = float(sys.argv[1]), int(sys.argv[2])
config = sys.argv[3] if len(sys.argv) > 3 else "spring_boom.yaml"
sets = sys.argv[4:] or ["cpg.reset_offset_rad=0.3"]
cfg, w, acfg = setup(config, sets)
local, g, J = gait_and_jacobian(cfg, w, acfg)
ev, V = np.linalg.eig(J)
k = int(np.argmax(abs(ev)))
lam, v = ev[k].real, V[:, k].real
iw = g.cond.names.index("omega_ref")
v = v / v[iw]
S_ = np.linspace(-S, S, N)
ys = np.array([local.stride(g.tmpl, g.x + s * v, g.cond)[iw] - g.x[iw] for s in S_])
sl = np.diff(ys) / np.diff(S_)
print(f"lambda {lam:.4f}; unaligned {local.unaligned}")
for i, s in enumerate(S_):
    print(f"s={s:+.5f} y={ys[i]:+.6e} secant={ys[i] / s if s else float('nan'):.4f}"
          + (f" slope->next {sl[i]:.4f}" if i < len(sl) else ""))
