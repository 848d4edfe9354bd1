# The spread of every metric over 20 perturbed starts of the defaults (sim.init_noise_rad on the
# initial posture; seeds 1..20).
#   biped study configs/studies/seeds.yaml --out results/reproduce/seeds
# Measured on the defaults of issue 26 (free boom pitch, eq 17, the robust search's point) with
#   biped study configs/studies/seeds.yaml --workers 2 --out /tmp/downstream/seeds   (3 min 23 s wall, 2 workers, loaded)
# 20 of 20 walk 40 s; step period 0.391 +- 0.002 s (0.386-0.394), omega 8.03 +- 0.06 rad/s (7.96-8.16; the paper:
# 0.387 s, 8.12 rad/s); push tolerances on the 0.5 rad grid (mean, range over the seeds): forward with resetting max
# 2.89 N (2.88-3.06), min 1.31 N (1.25-1.38), max/min 2.1-2.3; backward with resetting 1.28 / 0.89 N; without
# resetting forward 0.89 / 0.66 N (0.87 N at phi = 1.1), backward 0.65 / 0.48 N. Resetting tolerates more at every
# phase of every seed, both ways (260 of 260 phase x seed pairs each way). D = 0.78 +- 0.01 (0.758-0.796): the
# start moves D by 0.04 at most; D's distance from the paper is the pushes' (a third of the paper's), not the seed.
name: seeds
description: 20 seeds of the defaults (initial-posture perturbation) - the spread of every metric
base:
  sim.duration_s: 40
  sim.log_every: 20
  sweep.warmup_s: 40
  sweep.phase_step_rad: 0.5
stages: [walk, sweep]
seeds: 20
