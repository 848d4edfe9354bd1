"""Hypothesis (a) of issue 28 item 5: does the state carry anything past the map's coordinates? A continuous
fork pushed from the fixed point gives sections x_0, x_1, ...; the map restarted from each x_k (P(x_k): the
template with x_k's coordinates) should give x_{k+1}. Prints |P(x_k) - x_{k+1}| in omega_ref and overall, and the
detector / walker state a continuous fork carries that apply() takes from the template."""

import sys

import numpy as np

from bipedcli.experiments.stability.decay import PUSH_PHASE_RAD
from research.floquet_common import gait_and_jacobian, setup

force = float(sys.argv[1]) if len(sys.argv) > 1 else 0.1
config = sys.argv[2] if len(sys.argv) > 2 else "spring_boom.yaml"
sets = sys.argv[3:] or ["cpg.reset_offset_rad=0.3"]
cfg, w, acfg = setup(config, sets)
local, g, J = gait_and_jacobian(cfg, w, acfg)
cond, tmpl = g.cond, g.tmpl
iw = cond.names.index("omega_ref")
sim = local.sim
snap = local.apply(tmpl, g.x, cond)
local.start(snap, cond, tmpl.t_event, tmpl.phi_ref0, tmpl.step_s)
local.run_until(phase=PUSH_PHASE_RAD)
t0 = sim.time
sim.push = (t0, t0 + cfg.sweep.push_duration_s, force)
xs, extra = [], []
for k in range(10):
    local.run_until(n_events=1, leg="L")
    x, snp, ev = local.section()
    if sim.time > t0 + cfg.sweep.push_duration_s:
        sim.push = (0.0, 0.0, 0.0)
    xs.append(x)
    c = sim.ctrl
    extra.append({"t-last": sim.time - sim.det.last_time, "det": sim.det.get_state(), "phi_ref": c.phi_ref,
                  "omega_list": getattr(c, "omega", None), "step_est": local.step_est, "t-t_event": sim.time - local.t_event})
print("template: t-last", tmpl.snap["det"], "phi_ref", tmpl.snap["ctrl"][1])
for k in range(len(xs) - 1):
    y = local.stride(tmpl, xs[k], cond)
    err = y - xs[k + 1]
    dev = xs[k + 1] - g.x
    jpred = g.x + J @ (xs[k] - g.x) - xs[k + 1]
    print(f"k={k}: omega dev {dev[iw]:+.3e}; P(x_k) - x_(k+1): omega {err[iw]:+.3e}, max scaled {np.max(np.abs(err) / g.scale):.2e} "
          f"at {cond.names[int(np.argmax(np.abs(err) / g.scale))]}; J-pred err omega {jpred[iw]:+.3e}")
    e = extra[k]
    print(f"     t-last {e['t-last']:.6f} t-t_event {e['t-t_event']:.6f} phi_ref {e['phi_ref']:.6f} det {e['det']}")
