# Issue 28 (the Floquet check on the defaults): floquet.json's walk check (the walk's decay of omega_ref's deviation
# after a push against the stride map's prediction of the same fit, `agrees` within 0.05) on the default robot at
# K = 0.2, 0.5, 0.8 and three time steps. Run:
#   biped study configs/studies/floquet_defaults.yaml --workers 2 --out results/floquet_defaults
# The table's columns walk_decay_phase_reset, map_decay_phase_reset, walk_check_agrees_phase_reset and
# walk_noise_phase_reset_rad_s (the largest standard error of the walk's mean deviation) say it.
# Measured 2026-12-24 by this study (458 s, 1 worker; `biped analyze floquet --set cpg.adaptation_gain=K --set
# sim.timestep_s=DT` gives the same numbers). The walk's decay is the mean over 16 starts 10 strides apart along the
# converged walk (+- its jackknife standard error), the push the smallest resolved (0.125 or 0.177 N here):
#   K 0.2, 1 ms: max |lambda| 0.945, walk 0.989 +- 0.024, map 1.010: agrees (0.021); one walk's spread 0.078
#        0.5 ms: 0.934, 0.944 +- 0.018 / 0.959: agrees (0.015); 0.027;  0.25 ms: 0.927, 0.926 +- 0.012 / 0.910 (0.016)
#   K 0.5, 1 ms: 0.893, 0.954 +- 0.025 / 0.956: agrees (0.003); 0.093
#        0.5 ms: 0.877, 0.906 +- 0.018 / 0.904 (0.002); 0.025;  0.25 ms: 0.866, 0.884 +- 0.013 / 0.886 (0.002); 0.014
#   K 0.8, 1 ms: 0.856, 0.959 +- 0.024 / 0.966: agrees (0.007); 0.091
#        0.5 ms: 0.835, 0.905 +- 0.023 / 0.896 (0.010); 0.037;  0.25 ms: 0.821, 0.854 +- 0.019 / 0.862 (0.008); 0.019
# All nine agree, all resolved (2 standard errors within the 0.05), all linear (J^k's fit within 0.05 of the map's).
# With the next push scaled by what the last one lacked (decay.next_push, after this study was run): the three 1 ms
# points measured again, the same pushes and numbers; the finer steps not measured again.
# Before (one walk, a 0.5 N push, its noise a 1 mN push's largest deviation) K 0.2 and K 0.8 at 1 ms did not agree
# (1.020 / 0.955 and 0.945 / 1.020), nor K 0.8 at 0.5 ms. Why (scripts kept out of the package): one walk is one
# sample of its own grid noise. A 1 mN push moves a detected step period by 1-6 ms within two strides; the forks then
# meet their touchdowns at other sub-steps, each a jump of omega_ref, which the slow complex pair (0.94 +- 0.096i at
# K 0.2) integrates into a wander of 0.04-0.11 rad/s; it falls with the time step (one walk's spread 0.08-0.09,
# 0.025-0.037, 0.013-0.019 rad/s at 1, 0.5, 0.25 ms). The K 0.2 walk's flat 0.31 rad/s of strides 17-30 is such an
# excursion: followed 120 strides, it crosses zero near stride 45, undershoots to -0.08 and comes back, and the
# unpushed walk's omega_ref wanders over 7.97-8.14 rad/s without a trend (the warm-up is converged; its snapshot at
# 8.13 against the fixed point's 8.03, and over 24 starts the deviation at stride 20 goes with the start's omega_ref,
# correlation 0.73, at stride 10 against the unpushed walk's own drift, -0.77). Averaged over
# 24 starts the same 0.5 N push peaks at 0.241 rad/s (strides 11-12) and is 0.075 at stride 29, the map's forks'
# 0.237 and 0.056 (0.976 +- 0.009 against 0.970 over strides 2-29), while the 24 single walks gave 0.85 to 1.03.
# On K 0.8 a 0.5 N push sent 2 of 16 walks off the gait (omega_ref 1.2-1.8 rad/s away after 30 strides, growing),
# and the map's forks were far from J^k (1.02 against 0.94): hence the smallest resolved push.
name: floquet_defaults
description: "the Floquet walk check on the defaults at K 0.2, 0.5, 0.8 and three time steps"
stages: [walk, floquet]
design:
  kind: grid
  keys:
    cpg.adaptation_gain: [0.2, 0.5, 0.8]
    sim.timestep_s: [0.001, 0.0005, 0.00025]
