# The former default gait (before issue 17), kept as a named variant: a boom that holds the torso
# upright with a pitch spring-damper to the world (10 Nm/rad, 0.5 Nms/rad) and phase resetting with
# an offset alpha = 0.25 rad. Neither is the paper's: its boom only keeps the robot in the sagittal
# plane (pitch free) and its simulation resets by eq 17 without offset. With these two crutches the
# former torso (centre of mass 5 cm above the hip axis), gains and first step walk; without them they
# fall in the first step. Use:
#   biped walk --config spring_boom.yaml --out results/spring_boom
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
  reset_offset_rad: 0.25
  hip_offset_rad: 0.186
  coupling_gain: 1.8
  reference_gain: 11.8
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
