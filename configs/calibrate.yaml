# biped calibrate configs/calibrate.yaml --out results/reproduce/calibration
# Fits assumptions that move the push numbers (the boom's effective masses, the survival criterion)
# to the stepping period, omega and the forward-with-reset push numbers; backward and without-reset
# numbers are held out. No reset offset (eq 17 of the simulation has none: moving phase 0 away from
# the heel strike is not fitted) and only keys the defaults use (the bearing's dry friction is 0 there).
# The fit and its check finish in under 15 minutes on 2 cores (a 0.5 rad push grid of only the
# forward-with-reset series while fitting; the full 0.1 rad grid of all four series for the defaults
# and the calibrated config at the end); then the calibrated config is walked over the robustness
# set's quick settings (configs/robustness.yaml: seeds 1..2, 25 s walks) into OUT/robustness.
name: calibrate
description: the boom's effective masses and the survival criterion fitted to period, omega and forward-with-reset push numbers
base:
  sim.duration_s: 40
  sim.log_every: 20
  sweep.warmup_s: 40
parameters:
  robot.boom.mass_x_kg: [1.0, 2.0]
  robot.boom.mass_z_kg: [0.6, 1.2]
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
  robustness: true
robust:
  seeds: 10
  duration_s: 7.0
  penalty: 1.0
