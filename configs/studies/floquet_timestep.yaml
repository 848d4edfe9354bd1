# Issue 28 item 5: why the Floquet multiplier and the walk's decay disagreed on the spring boom at
# alpha = 0.3 (max |lambda| 0.757, the walk 0.837). The stride map's local slope is the 1 ms grid's:
# it moves with the time step while the walk does not. Run with the spring boom's config:
#   biped study configs/studies/floquet_timestep.yaml --config spring_boom.yaml --out results/floquet_timestep
# Measured 2026-12-23 with `biped analyze floquet --config spring_boom.yaml --set cpg.reset_offset_rad=0.3
# --set sim.timestep_s=...` (the same points as this study), with phase resetting:
#   timestep 1 ms: max |lambda| 0.757, the walk's decay 0.837, the forks' strides after the walk's push 0.822
#   0.5 ms: 0.805 / 0.837 / 0.825;  0.25 ms: 0.828 / 0.822 / 0.827 (agrees with J^k itself).
# floquet.json's `agrees` compares the walk with the forks' strides after the same push; `linear` says
# whether J^k (the multipliers) predicts it too (false at 1 ms here).
# Measured 2026-12-24 by this study (135 s, 1 worker) with the walk's decay as the mean over 16 starts along the
# walk (+- its standard error) and the smallest push that resolves it (issue 28, configs/studies/floquet_defaults.yaml):
#   1 ms: max |lambda| 0.757, walk 0.832 +- 0.003 (0.5 N), forks 0.823, J^k 0.763: agrees (0.009), linear false
#   0.5 ms: 0.805, 0.839 +- 0.003 (0.25 N) / 0.829, J^k 0.810: agrees (0.010), linear
#   0.25 ms: 0.828, 0.835 +- 0.004 (0.125 N) / 0.832, J^k 0.832: agrees (0.003), linear
# With the next push scaled by what the last one lacked (decay.next_push, after this study was run; the finer steps
# not measured again): 1 ms 0.844 +- 0.005 (0.415 N) / forks 0.824: agrees (0.020), linear false.
# (one walk's spread 0.010, 0.005, 0.002 rad/s: on the spring boom the walk's grid noise is a tenth of the free
# boom's; the 1 ms difference of 0.009 is 3 standard errors, a real but small grid effect within the tolerance). The touchdown-phase sawtooth and the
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
