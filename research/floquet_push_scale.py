"""Issue 28 item 5: the aligned forks' own decay of omega_ref's deviation for pushes from 1 mN to 1 N, beside the
dominant multiplier of J at eps = 1e-6: at what size does the map's slope change?"""

import sys

import numpy as np

from bipedcli.experiments.stability.decay import PUSH_PHASE_RAD
from research.floquet_common import gait_and_jacobian, pushed_fork_omegas, setup

config = sys.argv[1] if len(sys.argv) > 1 else "spring_boom.yaml"
sets = sys.argv[2:] or ["cpg.reset_offset_rad=0.3"]
cfg, w, acfg = setup(config, sets)
local, g, J = gait_and_jacobian(cfg, w, acfg)
print("max |lambda|", max(abs(np.linalg.eigvals(J))))
for force in (0.001, 0.01, 0.03, 0.1, 0.3):
    xs, iw = pushed_fork_omegas(local, g, force, PUSH_PHASE_RAD, cfg.sweep.push_duration_s, 12)
    d = np.abs(xs[:, iw])
    r = d[1:] / d[:-1]
    print(f"F={force:g}: dev", " ".join(f"{x:.2e}" for x in d), "\n   ratio", " ".join(f"{x:.3f}" for x in r),
          "unaligned", local.unaligned)
