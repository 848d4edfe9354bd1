# Issue 26 item 2: the most robust paper robot found so far (free boom pitch, eq 17 with alpha = 0, no spring):
# overrides on top of configs/default.yaml (round values; the keys the search moved). Found by
# the evolutionary search script (branch search, not in the package)), then measured on the full
# robustness set (the set's evaluator (branch search): seeds 1..10, 60 s each; the closing note of issue 26, round 2026-12-23 has the table).
# New silent-parameter key (our assumption): robot.foot_radius_m, a round foot of 2.5 cm (the model's sphere: 2 cm).
# Measured: 242/300 of the robustness set (today's defaults 176/300): K 0.2, 0.5, 0.8 entrained 10/10 each, the
# OpenSim csv and .mot 10/10; falls on the seesaw, the stop, the hardware settings and torso com_x +-1 cm (0/10
# each). Pushes: D = 0.75 (forward max 3.1 N, min 1.25 N; forward max/min 2.5; with/without reset at 1.1 3.3;
# backward better with resetting): it breaks D <= 0.25. Stride-to-stride omega noise 0.015 rad/s (mean over seeds).
# Use:
#   biped walk --config configs/robust_free.yaml --out results/robust
robot:
  foot_radius_m: 0.025
  boom:
    mass_x_kg: 1.6
    mass_z_kg: 0.9
    bearing_damping: 0.01
  torso:
    com_x_m: 0.014
    com_z_m: -0.005
    inertia_kgm2: 0.021
pd:
  kp_hip: 5.0
  kd_hip: 0.09
  kp_knee: 13.0
  kd_knee: 0.025
cpg:
  hip_offset_rad: -0.1
  coupling_gain: 2.3
  reference_gain: 12.5
heel_strike:
  on_threshold_n: 1.8
  min_air_s: 0.05
  refractory_s: 0.15
first_step:
  front_hip_rad: 0.34
  front_knee_rad: 0.07
  rear_hip_rad: -0.01
  rear_knee_rad: 0.0
  settle_s: 0.18
  shift_front_hip_rad: -0.35
  shift_rear_hip_rad: -0.3
  shift_rear_knee_rad: 0.29
  shift_s: 0.17
  swing_s: 0.06
  swing_knee_rad: 0.68
