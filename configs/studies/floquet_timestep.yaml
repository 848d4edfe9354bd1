# Issue 28 item 5: why the Floquet multiplier and the walk's decay disagreed on the spring boom at
# alpha = 0.3 (max |lambda| 0.757, the walk 0.837). The stride map's local slope is the 1 ms grid's:
# it moves with the time step while the walk does not. Run with the spring boom's config:
#   biped study configs/studies/floquet_timestep.yaml --config spring_boom.yaml --out results/floquet_timestep
# Measured 2026-12-23 with `biped analyze floquet --config spring_boom.yaml --set cpg.reset_offset_rad=0.3
# --set sim.timestep_s=...` (the same points as this study), with phase resetting:
#   timestep 1 ms: max |lambda| 0.757, the walk's decay 0.837, the forks' strides after the walk's push 0.822
#   0.5 ms: 0.805 / 0.837 / 0.825;  0.25 ms: 0.828 / 0.822 / 0.827 (agrees with J^k itself).
# floquet.json's `agrees` compares the walk with the forks' strides after the same push; `linear` says
# whether J^k (the multipliers) predicts it too (false at 1 ms here). The touchdown-phase sawtooth and the
# friction-pyramid event behind it (README, "biped analyze") were found with scripts kept out of the
# package (branch floquet of this round).
name: floquet_timestep
description: "max |lambda| and the walk's decay against the time step, spring boom at alpha 0.3"
base:
  cpg.reset_offset_rad: 0.3
stages: [walk, floquet]
design:
  kind: grid
  keys:
    sim.timestep_s: [0.001, 0.0005, 0.00025]
