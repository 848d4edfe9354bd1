# A second outside planar walker (issue 27): dm_control's suite walker (dm_control/suite/walker.xml, read in place
# from the installed package: pip install dm_control; nothing of it is copied here), given its own robot section.
# Measured on dm_control 1.0.54's model: 28.6 kg (a 10.7 kg torso), 1.3 m, rootz/rootx/rooty, hips -20..100 deg
# (flexion positive, as the paper's), knees -150..0 deg (flex negative: sign -1), ankles -45..45 deg, motors
# gear 100/50/20 (hip/knee/ankle) with ctrlrange -1..1, 2.5 ms Euler step, feet as capsule geoms, no contact sensor.
#   biped walk --config dm_walker.yaml --set seed=1
# The gait values are ours and not tuned for it beyond a short search: see the README's Walker2d section.
# Measured 2026-12-24 on dm_control 1.0.54's walker.xml read from its wheel unpacked outside any venv (pip download
# dm-control --no-deps; --set robot.model=PATH/dm_control/suite/walker.xml): it does NOT walk; seeds 1-3 fall in the
# first step at 1.18-1.35 s (torso pitched over, 0 heel strikes), and so did 310 random first steps with omega0
# 4-7 rad/s, hip offset -0.3..0.2, knee offset 0..0.4 (seeds 1-2, 6 s; the longest 3.2 s), and 219 more that drew
# the pd gains (hip kp 100-800, knee 100-500, ankle 10-120), r0 0.5-1.1, K 0.1-0.5, the ankle offset and
# heel_strike.alternate as well (seed 1, 8 s; the longest 3.6 s).
robot:
  foot_radius_m: null  # the former default, pinned (issue 26)
  model: dm_control:suite/walker.xml
  root: free
  legs: "L: hip=left_hip knee=left_knee ankle=left_ankle foot=left_foot; R: hip=right_hip knee=right_knee ankle=right_ankle foot=right_foot"
  signs: {knee: -1}
  foot_friction: null
  contact_timeconst_s: null
  boom:
    mass_z_kg: 0.863873  # the former default, pinned (issue 26)
    mass_x_kg: 1.33064  # the former default, pinned (issue 26)
    bearing_damping: 0.00819891  # the former default, pinned (issue 26)
  torso:
    inertia_kgm2: 0.0184132  # the former default, pinned (issue 26)
    com_z_m: -0.00604773  # the former default, pinned (issue 26)
    com_x_m: 0.0115612  # the former default, pinned (issue 26)
sim:
  timestep_s: null
  fall_height_m: 0.7
heel_strike:
  refractory_s: 0.15205  # the former default, pinned (issue 26)
  min_air_s: 0.0478836  # the former default, pinned (issue 26)
  on_threshold_n: 15.0
  off_threshold_n: 2.0
sweep:
  force_max_n: 240.0
  coarse_step_n: 20.0
  resolution_n: 1.0
pd:
  kp_hip: 300
  kd_hip: 15
  kp_knee: 300
  kd_knee: 10
  kp_ankle: 60
  kd_ankle: 3
cpg:
  reference_gain: 11.4346  # the former default, pinned (issue 26)
  coupling_gain: 2.5  # the former default, pinned (issue 26)
  omega0_rad_s: 5.7
  hip_offset_rad: -0.1
  knee_offset_rad: 0.3
  ankle_offset_rad: 0.0
first_step:
  front_hip_rad: 0.2
  front_knee_rad: 0.05
  rear_hip_rad: -0.2
  rear_knee_rad: 0.1
  shift_front_hip_rad: -0.1
  shift_rear_hip_rad: -0.3
  shift_rear_knee_rad: 0.6
  shift_s: 0.3
  swing_s: 0.3
  swing_knee_rad: 0.8
  settle_s: 0.3
