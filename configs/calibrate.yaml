# biped calibrate configs/calibrate.yaml --out results/reproduce/calibration
# Fits assumptions that move the push numbers (the boom's effective mass and bearing friction, reset
# offset alpha, the survival criterion) to the stepping period, omega and the forward-with-reset
# push numbers; backward and without-reset numbers are held out. Finishes in under 15 minutes on
# 2 cores (a 0.5 rad push grid of only the forward-with-reset series while fitting; the full
# 0.1 rad grid of all four series for the defaults and the calibrated config at the end).
name: calibrate
description: boom mass and bearing friction, reset offset alpha and survival criterion fitted to period, omega and forward-with-reset push numbers
base:
  sim.duration_s: 40
  sim.log_every: 20
  sweep.warmup_s: 40
parameters:
  robot.boom.mass_x_kg: [1.0, 2.0]
  robot.boom.bearing_friction_nm: [0.01, 0.03]
  cpg.reset_offset_rad: [0.0, 0.8]
  sweep.min_progress_m: [0.05, 0.4]
targets: [step_period_s, omega_rad_s, fwd_reset_max_n, fwd_reset_min_n]
fit_overrides:
  sweep.phase_step_rad: 0.5
fall_penalty: 3.0
optimizer:
  popsize: 5
  maxiter: 7
  seed: 1
  tol: 0.01
check:
  seeds: 10
  duration_s: 60
robust:
  seeds: 10
  duration_s: 7.0
  penalty: 1.0
