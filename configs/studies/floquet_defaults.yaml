# Issue 28 (the Floquet check on the defaults): floquet.json's walk check (the walk's decay of omega_ref's deviation
# after a push against the stride map's prediction of the same fit, `agrees` within 0.05) on the default robot at
# K = 0.2, 0.5, 0.8 and three time steps. Run:
#   biped study configs/studies/floquet_defaults.yaml --workers 2 --out results/floquet_defaults
# The table's columns walk_decay_phase_reset, map_decay_phase_reset, walk_check_agrees_phase_reset and
# walk_noise_phase_reset_rad_s (what a 1 mN push's deviation grows to: the walk's own noise) say it.
# Measured 2026-12-24 by this study (2 min, 2 workers; `biped analyze floquet --set cpg.adaptation_gain=K --set
# sim.timestep_s=DT` gives the same numbers):
#   K 0.5, 1 ms: max |lambda| 0.893, walk 0.997, map 1.039: agrees (0.042); noise 0.20 rad/s
#          0.5 ms: 0.877, 0.917 / 0.943: agrees (0.025); noise 0.033;  0.25 ms: 0.866, 0.914 / 0.871: agrees (0.043)
#   K 0.2, 1 ms: 0.945, walk 1.020, map 0.955: does NOT agree (0.065); noise 0.087
#          0.5 ms: 0.934, 0.976 / 0.973: agrees (0.004); noise 0.045;  0.25 ms: 0.927, 0.944 / 0.921: agrees (0.023)
#   K 0.8, 1 ms: 0.856, walk 0.945, map 1.020: does NOT agree (0.075); noise 0.090
#          0.5 ms: 0.835, 0.935 / 0.871: does not (0.065); noise 0.037;  0.25 ms: 0.821, 0.910 / 0.896: agrees (0.014)
# Our reading: the walk meets its heel strikes on the time step's grid, the stride map's forks meet them exactly; on
# this gait (a slow complex pair near 0.9) the walk's own grid noise grows to 0.09-0.2 rad/s at 1 ms, half the
# deviation its push makes, and the two deviations part after 4-8 strides. With a finer step the walk's noise falls
# (0.015-0.045 rad/s) and the walk and the map agree (but K 0.8 at 0.5 ms): at 1 ms it is the walk's fit that is
# noise-limited on these settings, not a state missing from the map (the spring boom at alpha 0.3:
# floquet_timestep.yaml). Not shown further; the multipliers are 1 ms values.
name: floquet_defaults
description: "the Floquet walk check on the defaults at K 0.2, 0.5, 0.8 and three time steps"
stages: [walk, floquet]
design:
  kind: grid
  keys:
    cpg.adaptation_gain: [0.2, 0.5, 0.8]
    sim.timestep_s: [0.001, 0.0005, 0.00025]
