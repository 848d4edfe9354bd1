# A variant (not the paper's procedure): the paper's Section 6 hardware settings (omega0 = 5.71 rad/s, the
# annealed gain K = K0 / n with K0 = 0.05, the reset offset alpha = 0.8 rad) with the HUMAN recording (the
# bundled demo) on the spring-boom variant of the robot (configs/spring_boom.yaml: a pitch spring to the world,
# the former torso, gains and first step). This was configs/experiment.yaml until the paper's own procedure
# (a recording of the robot's successful walk, on the default robot) took its place: these settings walk here
# (tests/test_experiment.py), they fall on the default robot. Use:
#   biped reproduce --config experiment_spring_boom.yaml --out results/experiment_spring_boom
robot:
  foot_radius_m: null  # the former default, pinned (issue 26)
  boom:
    pitch: spring
    pitch_stiffness: 10.0
    pitch_damping: 0.5
    bearing_friction_nm: 0.0
    bearing_damping: 0.0
    mass_x_kg: 0.0
    mass_z_kg: 0.0
  torso:
    com_x_m: 0.0
    com_z_m: 0.05
    inertia_kgm2: 0.004
pd:
  kp_hip: 11.5
  kd_hip: 0.27
  kp_knee: 18.4
  kd_knee: 0.094
cpg:
  reset_offset_rad: 0.8
  hip_offset_rad: 0.186
  coupling_gain: 1.8
  reference_gain: 11.8
  omega0_rad_s: 5.71
  anneal: true
  anneal_k0: 0.05
heel_strike:
  on_threshold_n: 1.0
  min_air_s: 0.05
  refractory_s: 0.12
first_step:
  front_hip_rad: 0.11
  front_knee_rad: 0.08
  rear_hip_rad: -0.03
  rear_knee_rad: 0.086
  settle_s: 0.1
  shift_front_hip_rad: -0.12
  shift_rear_hip_rad: -0.03
  shift_rear_knee_rad: 0.63
  shift_s: 0.27
  swing_s: 0.11
  swing_knee_rad: 0.68
