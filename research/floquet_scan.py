"""Issue 28 item 5: the stride map along its dominant eigenvector, finely sampled: P(x* + s v) - x* - s lambda v
(the residual from the Jacobian's line) against s; jumps show a staircase (an event met on the 1 ms grid)."""

import sys
import time

import numpy as np

from research.floquet_common import gait_and_jacobian, setup

config = sys.argv[1] if len(sys.argv) > 1 else "spring_boom.yaml"
sets = sys.argv[2:] or ["cpg.reset_offset_rad=0.3"]
cfg, w, acfg = setup(config, sets)
local, g, J = gait_and_jacobian(cfg, w, acfg)
ev, V = np.linalg.eig(J)
k = int(np.argmax(abs(ev)))
lam, v = ev[k].real, V[:, k].real
iw = g.cond.names.index("omega_ref")
v = v / v[iw]  # s = omega_ref's deviation (rad/s)
t0 = time.time()
S = np.linspace(-4e-3, 4e-3, 81)
rows = []
for s in S:
    y = local.stride(g.tmpl, g.x + s * v, g.cond) - g.x
    rows.append((s, y[iw], y[iw] - lam * s, y @ v / (v @ v)))
print(f"lambda {lam:.4f}; {len(S)} strides in {time.time() - t0:.1f} s")
prev = None
for s, yw, res, proj in rows:
    slope = "" if prev is None else f"{(yw - prev[1]) / (s - prev[0]):.4f}"
    print(f"s={s:+.5f}  dy_omega={yw:+.6e}  resid={res:+.3e}  local slope {slope}")
    prev = (s, yw)
