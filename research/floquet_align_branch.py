"""Issue 28 item 5: along the pushed fork's deviation delta (x_k - x*), where the stride map jumps (l ~ 0.12 on the
spring boom at alpha 0.3): the shortened steps the walker takes (their time and length) and the section's dq of each
joint, for l on a fine grid."""

import sys

import numpy as np

from bipedcli.experiments.stability.decay import PUSH_PHASE_RAD
from research.floquet_common import gait_and_jacobian, pushed_fork_omegas, setup

force, kk, l0, l1, N = float(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
cfg, w, acfg = setup("spring_boom.yaml", ["cpg.reset_offset_rad=0.3"] + sys.argv[6:])
local, g, J = gait_and_jacobian(cfg, w, acfg)
xs, iw = pushed_fork_omegas(local, g, force, PUSH_PHASE_RAD, cfg.sweep.push_duration_s, kk + 1)
delta = xs[kk]
sim = local.sim
orig = sim.partial_step
log = []


def partial(frac):
    log.append((round(sim.time, 6), frac / local.dt))
    orig(frac)


sim.partial_step = partial
names = g.cond.names
idx = [i for i, n in enumerate(names) if n.startswith("dq_") or n == "omega_ref"]
prev = None
for l in np.linspace(l0, l1, N):
    log.clear()
    y = local.stride(g.tmpl, g.x + l * delta, g.cond) - g.x
    lin = l * (J @ delta)
    e = (y - lin) / g.scale
    print(f"l={l:.4f} partial steps {[(t, round(f, 4)) for t, f in log]} "
          f"err {' '.join(f'{names[i]}={e[i]:+.2e}' for i in idx)}")
