# Issue 26 item 2, the locked-boom alternative (a tether boom that holds the torso upright; eq 17, alpha = 0):
# the locked-boom search's best (the evolutionary search script (branch search, not in the package)), overrides on top of the defaults.
# Full robustness set 271/300 (the closing note of issue 26, round 2026-12-23): seesaw, stop, hardware settings and every model margin 10/10,
# but the step period is the CPG's, not the mechanics': 0.41 s at K 0.2, 0.39 at 0.5, 0.37 at 0.8 (Fig. 5 misses 3%).
#   biped walk --config configs/locked_boom.yaml --out results/locked
robot:
  foot_radius_m: null  # the former default, pinned (issue 26)
  boom:
    pitch: locked
    bearing_damping: 0.01
    mass_x_kg: 0.5
    mass_z_kg: 0.0
  torso:
    com_x_m: -0.002
    com_z_m: 0.05
    inertia_kgm2: 0.004
pd:
  kp_hip: 11.5
  kd_hip: 0.31
  kp_knee: 14.0
  kd_knee: 0.094
cpg:
  reset_offset_rad: 0.0
  hip_offset_rad: 0.186
  coupling_gain: 1.8
  reference_gain: 15.5
heel_strike:
  on_threshold_n: 0.9
  min_air_s: 0.06
  refractory_s: 0.11
first_step:
  front_hip_rad: 0.14
  front_knee_rad: 0.08
  rear_hip_rad: -0.03
  rear_knee_rad: 0.086
  settle_s: 0.06
  shift_front_hip_rad: -0.12
  shift_rear_hip_rad: 0.01
  shift_rear_knee_rad: 0.63
  shift_s: 0.3
  swing_s: 0.1
  swing_knee_rad: 0.68
sim:
  # the former stop (the leg that struck ahead, hips +-0.25): with the torso held upright it comes to rest 10 of 10
  # (--stop-at 20, seeds 1..10); the defaults' last step, tuned to the free torso's lean, 7 of 10 (seeds 5, 7, 9 fall)
  stop_posture: strike_ahead
