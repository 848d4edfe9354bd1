# bipedcli defaults: the paper's values where it gives one; where the paper is silent the
# value is our choice (each field's description in bipedcli/settings/config.py says which).
seed: 0
demo:
  path: null
  format: auto
  csv:
    time_column: time_s
    hip_column: hip_flexion_deg
    knee_column: knee_flexion_deg
    hip_sign: 1
    knee_sign: 1
    ankle_column:
    - ankle_dorsiflexion_deg
    - ankle_flexion_deg
    ankle_sign: 1
    units: deg
  mot:
    time_column: time
    hip_column: hip_flexion_r
    knee_column: knee_angle_r
    hip_sign: 1
    knee_sign: -1
    ankle_column: ankle_angle_r
    ankle_sign: 1
    units: deg
  markers:
    time_column: TimeStamp
    x_suffix: .PosX
    y_suffix: .PosY
    trunk: RSHO
    hip: RGTRO
    knee: RLEK
    ankle: RLM
    heel: RHEE
    toe: RMT5
    vertical_force: FP2.ForY
    force_threshold: 0.1
  c3d:
    forward_axis: x
    vertical_axis: z
    vertical_force: null
    side: Right
  trc:
    forward_axis: x
    vertical_axis: y
  walk:
    leg: R
    from_s: 30.0
    angles: measured
  resample_hz: null
  max_gap_s: 0.1
  lowpass_hz: 6.0
  min_cycles: 2.0
  heel_strike: auto
  kinematic_delay_cycle: 0.048
period:
  min_period_s: 0.4
  max_period_s: 3.0
  zero_pad: 64
  n_harmonics: 6
  report: harmonic_fit
dmp:
  n_kernels: 30
  alpha_z: 25.0
  beta_z: 6.25
  mu: 1.0
  overlap: 0.5
  cycle_harmonics: 10
lwr:
  method: batch
  forgetting: 1.0
  epochs: 20
  p0: 1000000.0
  samples: 400
robot:
  model: null
  legs: null
  root: boom
  signs: null
  zeros: null
  boom:
    pitch: free
    pitch_stiffness: 10.0
    pitch_damping: 0.5
    bearing_friction_nm: 0.0
    bearing_damping: 0.01
    mass_x_kg: 1.6
    mass_z_kg: 0.9
  torso:
    com_x_m: 0.014
    com_z_m: -0.005
    inertia_kgm2: 0.021
  knee_gear: 2.0
  motor_torque_limit_nm: 1.5
  foot_friction: 1.0
  contact_timeconst_s: 0.004
  contact_dmin: null
  foot_radius_m: 0.025
pd:
  kp_hip: 5.0
  kd_hip: 0.09
  kp_knee: 13.0
  kd_knee: 0.025
  kp_ankle: 2.0
  kd_ankle: 0.02
cpg:
  omega0_rad_s: 4.83
  adaptation: true
  adaptation_gain: 0.5
  anneal: false
  anneal_k0: 0.05
  phase_reset: true
  reset_offset_rad: 0.0
  reset_gain: 1.0
  amplitude_r0: 0.7
  knee_offset_rad: 0.375
  hip_offset_rad: -0.1
  ankle_offset_rad: null
  ankle_without_primitive: refuse
  coupling_gain: 2.3
  reference_gain: 12.5
heel_strike:
  on_threshold_n: 1.8
  off_threshold_n: 0.2
  min_air_s: 0.05
  refractory_s: 0.15
  alternate: false
  must_lead: true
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
  front_ankle_rad: null
  rear_ankle_rad: null
  mode: script
  step_s: 0.5
  lean_gain: 1.0
  torso_pitch_rad: 0.0
  timeout_s: 1.0
sim:
  duration_s: 20.0
  timestep_s: 0.001
  log_every: 5
  fall_height_m: 0.25
  fall_pitch_rad: 1.2
  init_noise_rad: 0.02
  stop_at_s: null
  stop_posture: last_step
  stop_hip_split_rad: 0.4
  stop_stance_split_rad: 0.25
  stop_knee_split_rad: 0.16
sweep:
  phase_step_rad: 0.1
  push_duration_s: 0.1
  force_max_n: 20.0
  coarse_step_n: 2.0
  resolution_n: 0.1
  scan_past_failure: 2
  judge_s: 2.0
  progress_window_s: 1.5
  min_progress_m: 0.3
  warmup_s: 20.0
  warmup_tolerance: 0.002
  warmup_max_s: 150.0
  bracket: scan
  bracket_step_n: 0.5
  bracket_segment: 16
  directions:
  - forward
  - backward
  conditions:
  - phase_reset
  - no_phase_reset
stumble:
  duration_s: 0.1
  force_max_n: 30.0
  coarse_step_n: 1.0
  resolution_n: 0.05
terrain:
  kind: flat
  surface: default
  feature_x_m: 1.0
  plate_length_m: 0.6
  plate_width_m: 0.3
  plate_thickness_m: 0.002
  plate_density_kg_m3: 7850.0
  pivot_height_m: 0.007
  slope_deg: 0.0
  slope_length_m: 2.0
  step_height_m: 0.0
  rough_rms_m: 0.003
  rough_correlation_m: 0.05
  rough_length_m: 3.0
  rough_seed: 0
