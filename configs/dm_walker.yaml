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
pd:                          # torque motors: the controller's PD, clipped at the motors' gear x ctrlrange (hips 100,
                             # knees 50, ankles 20 N m); searched (below)
  kp_hip: 300  # the stance hip holds the torso (the torso leans back 0.2 rad while walking)
  kd_hip: 40
  kp_knee: 130  # compliant: about the load's m g l (~140 N m/rad); the stance knee rests on its 0 limit
  kd_knee: 24
  kp_ankle: 130  # saturates at the ankles' 20 N m after 0.15 rad: the foot rolls under the ankle
  kd_ankle: 3
cpg:
  reference_gain: 2  # searched 1-12 (the 5-link's 11.4): the limb oscillators follow phi_ref loosely
  coupling_gain: 8  # searched 0.5-10 (the 5-link's 2.5)
  omega0_rad_s: 3.2  # the swing leg's pendulum (3.6 rad/s from the model: 8.9 kg, 0.54 m, 3.6 kg m^2 about the hip);
                     # eq 18 adapts it to this robot's step period (about 1 s)
  amplitude_r0: 1.2  # longer strides than the paper's r0 0.7
  adaptation_gain: 0.6  # K of eq 18 (the paper's Fig. 5: 0.2-0.8)
  hip_offset_rad: -0.13
  knee_offset_rad: 0.2  # the stance knee rests on its 0 limit (the start warns of it: by design)
  ankle_offset_rad: 0.12  # dorsiflexed against the demonstration's mean
first_step:                  # a statically stable start (issue 27; every value ours): the robot stands on the left
                             # (front) foot alone, the knee straight on its limit, the sole flat, the centre of mass
                             # over the sole, the right foot up behind, on stiff first-step ankles; then the ankles
                             # turn to the gait's pd gains and the body tips forward over the left foot while the
                             # right leg swings into the CPG's hand-over posture
  torso_pitch_rad: 0.0       # upright (the hips flex); standing, the hips' PD error under the weight sags it back
  front_hip_rad: -0.1
  front_knee_rad: 0.0        # straight, on its limit: a flexed knee on kp_knee 130 sags under the body
  rear_hip_rad: -0.2         # the right foot up, behind
  rear_knee_rad: 0.6
  settle_s: 3.0              # stand still: the seeds' perturbed postures come to rest in one state
  kp_ankle: 1000             # the first step's ankles (ours): stiff through the settle
  kd_ankle: 40
  ankle_gains_until: shift   # from the shift on the gait's ankles: the body tips forward over them
  shift_front_hip_rad: -0.35
  shift_rear_hip_rad: 0.35
  shift_rear_knee_rad: 0.6
  shift_s: 0.55
  swing_s: 0.05
  swing_knee_rad: 0.8
