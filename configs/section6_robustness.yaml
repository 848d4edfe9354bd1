# Why the paper's Section 6 settings fall on the default robot (issue 26): a robustness set (`biped robustness
# --set-file`) for configs/experiment.yaml that puts the paper's hardware numbers (omega0 5.71 rad/s, K = K0/n
# with K0 0.05, alpha 0.8) on the default CPG (omega0 4.83, constant K 0.5, alpha 0) one at a time.
#   biped robustness --config experiment.yaml --set-file section6_robustness.yaml --workers 2 --out R
# runs it on the bundled recording of the robot's walk (measured angles); on the walk's COMMANDED angles (the
# default gait's own trajectory, so the default CPG must walk):
#   biped walk --duration 60 --out W
#   biped robustness --config experiment.yaml --set demo.path=W --set demo.walk.angles=commanded \
#     --set demo.lowpass_hz=null --set-file section6_robustness.yaml --workers 2 --out R2
# Measured (branch section6, seeds 1..5, 60 s; passed/5, earliest fall), the bundled measured recording | the
# commanded angles of W:
#   as configured (all three)   0/5 1.59 s | 0/5 1.50 s
#   default CPG                 0/5 3.29 s | 5/5
#   + omega0 5.71               0/5 1.99 s | 1/5 2.64 s
#   + K0/n                      0/5 2.83 s | 0/5 3.73 s
#   + alpha 0.8                 0/5 1.56 s | 0/5 1.70 s
#   + omega0 5.71 + K0/n        0/5 2.23 s | 0/5 2.62 s
#   + omega0 8.2 + K0/n         0/5 2.01 s | 0/5 1.72 s
#   the defaults                5/5        | 5/5
# Read: each hardware number alone breaks the default robot's gait, even from the gait's own trajectory (the
# commanded column, where the default CPG walks 5/5); and the robot's MEASURED angles, replayed as the command,
# do not walk even with the default CPG (the servos' lag and attenuation: the hip moves 7 % less and ~30 ms later
# than commanded), while the human recording it was tuned on does.
name: section6
description: configs/experiment.yaml with the paper's hardware numbers put on the default CPG one at a time
seeds: 5
duration_s: 60
conditions:
  - name: as configured
    description: "the config under test (experiment.yaml: all three hardware numbers)"
  - name: default CPG
    description: omega0 4.83 rad/s, constant K 0.5, alpha 0 (the defaults' CPG) on the config's recording
    overrides: {cpg.anneal: false, cpg.omega0_rad_s: 4.83, cpg.reset_offset_rad: 0.0}
  - name: + omega0 5.71
    overrides: {cpg.anneal: false, cpg.omega0_rad_s: 5.71, cpg.reset_offset_rad: 0.0}
  - name: + K0/n
    overrides: {cpg.anneal: true, cpg.omega0_rad_s: 4.83, cpg.reset_offset_rad: 0.0}
  - name: + alpha 0.8
    overrides: {cpg.anneal: false, cpg.omega0_rad_s: 4.83, cpg.reset_offset_rad: 0.8}
  - name: + omega0 5.71 + K0/n
    overrides: {cpg.anneal: true, cpg.omega0_rad_s: 5.71, cpg.reset_offset_rad: 0.0}
  - name: + omega0 8.2 + K0/n
    description: the annealed gain started at the gait's converged frequency
    overrides: {cpg.anneal: true, cpg.omega0_rad_s: 8.2, cpg.reset_offset_rad: 0.0}
  - name: the defaults
    description: the human recording with the defaults' CPG and r0 (the default walk)
    overrides: {demo.path: null, cpg.amplitude_r0: 0.7, cpg.anneal: false, cpg.omega0_rad_s: 4.83, cpg.reset_offset_rad: 0.0}
