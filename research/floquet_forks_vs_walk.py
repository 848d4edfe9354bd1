"""Hypothesis (b)/(c) of issue 28 item 5: from the same push, omega_ref's deviation per stride in the plain walk
(decay._deviations), in the aligned forks' own nonlinear strides, and in J^k; and at half the push."""

import sys

import numpy as np

from bipedcli.experiments.stability.decay import PUSH_PHASE_RAD, _deviations
from bipedcli.experiments.sweep import make_snapshot
from research.floquet_common import gait_and_jacobian, pushed_fork_omegas, ratios, setup

config = sys.argv[1] if len(sys.argv) > 1 else "spring_boom.yaml"
sets = sys.argv[2:] or ["cpg.reset_offset_rad=0.3"]
cfg, w, acfg = setup(config, sets)
local, g, J = gait_and_jacobian(cfg, w, acfg)
ev = np.linalg.eigvals(J)
print("multipliers", np.round(sorted(abs(ev))[::-1][:4], 4))
snap = make_snapshot(cfg, w)
dur = cfg.sweep.push_duration_s
for force in (0.5, 0.25, 1.0):
    d = _deviations(cfg, w, snap, force, 20)
    print(f"walk   F={force}: ", " ".join(f"{x:.4f}" for x in d[:14]))
    print("   ratios", " ".join(ratios(d[:12])))
    xs, iw = pushed_fork_omegas(local, g, force, PUSH_PHASE_RAD, dur, 14)
    print(f"forks  F={force}: ", " ".join(f"{abs(x):.4f}" for x in xs[:, iw]))
    print("   ratios", " ".join(ratios(xs[:12, iw])))
    v = xs[0].copy()
    pred = [abs(v[iw])]
    for _ in range(13):
        v = J @ v
        pred.append(abs(v[iw]))
    print(f"J^k    F={force}: ", " ".join(f"{x:.4f}" for x in pred))
