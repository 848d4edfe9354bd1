# Partial phase resetting (cpg.reset_gain k: 1 = the paper's reset, 0 = none) against the gait's stability
# (max |lambda| of the Floquet multipliers), its push tolerance and its phase response.
#   biped study configs/studies/reset_gain.yaml --out results/reset_gain
# Measured on the defaults of issue 26 (free boom pitch, eq 17, the robust search's point; seed 0, 20 s walks, 1 rad
# push grid) with
#   biped study configs/studies/reset_gain.yaml --workers 2 --out /tmp/downstream/reset_gain
# it stops after 73 s with a traceback in the PRC stage (experiments/stability/prc.py prc_summary: np.nanargmax over
# a direction whose pushes all fell: it fails at k = 0.75, without resetting; at k = 0.5 already 6 of the 7 backward
# PRC pushes without resetting fall). The same points
# without the PRC,
#   biped study --stages walk,sweep,floquet --set cpg.reset_gain=0.0,0.25,0.5,0.75,1.0 --set sweep.phase_step_rad=1.0
#               --workers 2 --out /tmp/downstream/reset_gain_noprc          (1 min 45 s wall, 2 workers, loaded)
# k = 0 and 0.25 fall at 3.9 s and 5.0 s (torso too low, after the steps slowed to 0.56 / 0.51 s), so
# they have no pushes and no multipliers; k = 0.5 / 0.75 / 1.0 walk (period 0.403 / 0.397 / 0.394 s, omega 8.03 /
# 8.09 / 8.06 rad/s) and tolerate more the nearer k is to 1: forward with resetting max 2.00 / 2.56 / 2.94 N (min
# 1.25 N at each), backward max 0.94 / 1.13 / 1.19 N, min 0.75 / 0.88 / 0.88 N; D 0.90 / 0.81 / 0.77. Floquet with
# resetting: max |lambda| 0.893 at k = 1; at k = 0.5 and 0.75 the self-check fails (relative error 1.0 at
# eps = 1e-6: the Jacobian does not predict the stride map), no multipliers claimed; without resetting 1.09-1.11
# (not stable) at every k. On the defaults the map against k is therefore the falls below k = 0.5 and the pushes
# above, not a map of max |lambda|.
name: reset_gain
description: "max |lambda|, push tolerance and the PRC against the reset gain k"
base:
  sweep.phase_step_rad: 1.0
stages: [walk, sweep, floquet, prc]
design:
  kind: grid
  keys:
    cpg.reset_gain: [0.0, 0.25, 0.5, 0.75, 1.0]
