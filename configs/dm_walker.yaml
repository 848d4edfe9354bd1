# A second outside planar walker (issue 27): dm_control's suite walker (dm_control/suite/walker.xml, read in place
# from the installed package: pip install dm_control; nothing of it is copied here), given its own robot section.
# Measured on dm_control 1.0.54's model: 28.6 kg (a 10.7 kg torso), 1.3 m, rootz/rootx/rooty, hips -20..100 deg
# (flexion positive, as the paper's), knees -150..0 deg (flex negative: sign -1), ankles -45..45 deg, motors
# gear 100/50/20 (hip/knee/ankle) with ctrlrange -1..1, 2.5 ms Euler step, feet as capsule geoms, no contact sensor.
#   biped walk --config dm_walker.yaml --duration 60 --set seed=N
# Every value below the robot section is ours (the paper has neither this robot nor any of them), rounded.
# Measured (2026-12-24, dm_control 1.0.54's walker.xml read from its wheel unpacked outside any venv: pip download
# dm-control --no-deps; --set robot.model=PATH/dm_control/suite/walker.xml): seeds 0-10 walk 60 s, 61 steps,
# 0.54 m/s, step period 0.927 s (cv 0.006-0.011; left and right steps alike, 0.923-0.929 s), omega 3.38-3.40 rad/s
# at the end (the walk warns it still moves 0.5% over 20 steps; seed 1 walks 180 s, omega 3.36-3.39 from 30 s on);
# seeds 1-40 walk 20 s (40 of 40). The learned trajectory's hips reach 0.12 rad past their -20 deg extension limit
# and its knees 0.27 rad past straight: the rear hip and the stance knee rest on their limits (the start warns).
# The first step stands still first (walker2d.yaml's design): the ankles' 20 N m hold the 260 N above them only with
# the centre of mass within 7.6 cm of the ankle, and the sole (the capsule's segment) reaches from 4 cm behind the
# ankle to 16 cm ahead, and the stance knee sags under kp_knee 130 (0.12 rad here, 0.04 with the pitch +0.02), so the
# stand is a narrow window: the initial torso pitch -0.02 rad tips it back at 2.6-2.9 s, +0.04 forward at 1.9 s; +0.01
# stands with the centre of mass 5.5 cm ahead of the heel end and walks too, +0.02 (8.2 cm) stands but its hand-over
# falls at 4.8 s (seeds 1-4); the front hip the same (-0.08 and -0.12 fall); the rear hip -0.15 walks, -0.25 falls.
# At 3 s every seed stands on the left foot alone (279 N of 280 N), at rest (pitch rate, vx <= 0.01), torso pitch
# -0.171..-0.174 rad (sagged from 0 by the hips' PD error), the centre of mass 2.9 cm ahead of the left sole's heel
# end. The right heel strikes at 3.76 s on every seed, near the gait's own strike: pitch -0.24 rad, 1.10 m/s, the
# centre of mass 26 cm ahead of the left heel end and 24 cm behind the right (the gait's: -0.225, 1.01 m/s, 26 and
# 24 cm; the pitch rate 1.0 rad/s, the gait's 0.24).
# One value moved at a time (seeds 1-4, 30 s): the shift's and swing's values +-0.05 rad / 0.03-0.05 s / 0.1-0.2 rad,
# the rear knee +-0.1, omega0 +-0.2, r0 +-0.05, each offset +-0.03, K 0.4 and 0.8, kp_ankle +-30, kp_hip +-50 and
# kp_knee 160 and the settle 2 or 4 s walk 4 of 4; kp_knee 100 falls at 3.3-3.5 s (the shift). Twice the
# perturbation (sim.init_noise_rad 0.04, seeds 1-10, 20 s): 9 of 10 (seed 8 tips over in the stand at 1.6 s); 0.08: 4.
# K 0.2, 0.5, 0.8 walk 10 of 10 (60 s), and so do eq 18 off and phase resetting off (with or without eq 18): on flat
# ground this gait does not need the reset. Pushed (biped perturb sweep --config dm_walker.yaml --workers 1, 63
# phases, 2,265 trials, 32 s): with phase resetting 21.9-56.9 N forward (mean 36.5) and 11.9-48.8 N backward (mean
# 25.9), without it 21.9-45.6 N (32.9) and 11.3-36.3 N (21.7), of a 280 N weight; warm-up omega 3.40 rad/s, step
# 0.926 s, score D = 2.09 (against the 5-link paper's numbers, not this robot's).
# biped reproduce --quick --config dm_walker.yaml --set robot.model=PATH --workers 1: 140 s; K 0.2/0.5/0.8 walk 40 s
# (39-40 steps, 0.53-0.54 m/s), the sweep (D = 2.08), Floquet with phase resetting claims no multipliers (its
# self-check's error 0.68 > 0.5), without it max |multiplier| 1.21 (self-check 0.39) though that walk does not fall;
# GSN 0.14 with the reset, 0.09 without; the report.
# How they were found: the stand designed first (a grid of torso pitch, front hip, rear hip and knee, the front knee
# straight, checked at 3 s from seeds 0-3 with init noise up to 0.05 rad), the gait searched (random, then mutations
# scored on seeds 1-10 over 60 s), the shift and swing searched on grids, then the gait searched again scored on 8-9
# variants of the first step at once (seed 1, 30 s) so that it catches a range of hand-overs. Before (529 random first
# steps and gains, drawn before first_step.kp_ankle existed): every draw fell in its first step by 3.6 s.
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
  omega0_rad_s: 3.2  # below the swing leg's pendulum (3.6 rad/s from the model: 8.9 kg, 0.54 m below the hip,
                     # 3.65 kg m^2 about it; searched 2.5-8); eq 18 adapts it to 3.39 (a step of 0.927 s)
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
