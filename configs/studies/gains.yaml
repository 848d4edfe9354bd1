# Adaptation gain K x reset offset alpha -> stepping period and omega (walks only).
#   biped study configs/studies/gains.yaml --out results/reproduce/gains
# Measured on the defaults of issue 26 (free boom pitch, eq 17, the robust search's point; seed 0, 60 s walks) with
#   biped study configs/studies/gains.yaml --workers 2 --out /tmp/downstream/gains   (67 s wall, 12 walks, 2 workers)
# alpha = 0 (eq 17, the defaults) walks at every K: step period 0.392 / 0.382 / 0.393 s, omega 8.01 / 8.20 / 7.99 rad/s
# at K = 0.2 / 0.5 / 0.8 (the paper: 0.387 s, 8.12 rad/s; stride-to-stride CV of the period 0.3 %). Every alpha > 0
# falls at every K: 0.25 (the spring boom's value) at 13.4 / 8.6 / 5.7 s after slowing to 0.42-0.54 s steps,
# 0.5 at 1.5 s (torso pitched over after one step), 0.8 (the hardware settings' value, here at omega0 4.83 and
# fixed K) at 1.8 s (torso too low after three steps). The alpha axis is kept: it shows that on the free boom only
# eq 17 without offset walks (configs/spring_boom.yaml walks with its alpha 0.25 rad).
name: gains
description: adaptation gain K x reset offset alpha -> converged stepping period and omega
base:
  sim.duration_s: 60
  sim.log_every: 20
stages: [walk]
design:
  kind: grid
  keys:
    cpg.adaptation_gain: [0.2, 0.5, 0.8]
    cpg.reset_offset_rad: [0.0, 0.25, 0.5, 0.8]
