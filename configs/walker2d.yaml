# Gymnasium's Walker2d (issue 27): the model its users already have, read in place from the installed package
# (pip install bipedcli[gymnasium]; nothing of it is copied here). gymnasium 1.4.0's walker2d_v5.xml: rootx/rootz
# slides and a rooty hinge (no boom), thigh/leg/foot hinges per side about -y, hips and knees -150..0 deg,
# ankles -45..45 deg, torque motors gear 100 with ctrlrange -1..1 (100 N m), RK4 at 2 ms, a plane named "floor",
# density-based masses (23.7 kg: a 3.7 kg torso on 10 kg legs; the paper's 5-link has a 1 kg torso on 0.96 kg
# of legs), 1.25 m tall, no contact sensors.
#   biped walk --config walker2d.yaml --duration 60 --set seed=N
#   biped reproduce --quick --config walker2d.yaml --out results/walker2d
# Measured on the model (not its documentation): thigh_joint < 0 swings the thigh BACK (extension), so the hip
# sign is +1 (flexion positive, as the paper's) and its range -150..0 deg allows no flexion ahead of the torso
# axis: the learned hip trajectory must stay below 0 (the hip offset, checked at start: a warning names the joint
# and by how much), and the legs reach ahead of the body only with the torso leaning back. leg_joint < 0 bends
# the knee (sign -1); foot_joint > 0 lifts the toe (dorsiflexion, sign +1).
# Every value below is ours (the paper has neither this robot nor any of them), found on 2026-12-23 by a random
# search (about 5,000 walks: mutations of the best, 20 s from seeds 1-2, then 30-40 s from seeds 1-10) with the
# bundled demonstration's weights; the values are the search's to the last digit (the start is that sensitive).
# Keys not listed are the defaults (configs/default.yaml): eq 17 without offset, eq 18 with K = 0.5.
# NOT YET A GAIT: from seeds 1-10 over 60 s, seeds 1 and 2 walk (116 steps, 0.99 m/s), the others fall after
# 0.9-40 s (seeds 3, 4, 8 within the first 2 s); the OpenSim subject01 .mot's weights fall at 0.9-2.3 s from every seed.
seed: 1                      # a seed from which this config walks 60 s (see above): the walk, the sweep's
                             # warm-up and the analyses start from it (seed 0's unperturbed start falls)
robot:
  model: gymnasium:envs/mujoco/assets/walker2d_v5.xml
  root: free                 # no boom: the model's own root joints and torso (no boom masses, no bearing)
  # the legs, left first (the right leg's oscillators run pi behind); the feet are the foot geoms, which get a
  # touch sensor of their own shape at build time (robot/feet.py)
  legs: "L: hip=thigh_left_joint knee=leg_left_joint ankle=foot_left_joint foot=foot_left_geom; R: hip=thigh_joint knee=leg_joint ankle=foot_joint foot=foot_geom"
  signs: {knee: -1}          # the model's knees flex negative (measured above); hips and ankles as the paper's
  foot_friction: null        # the model's own contact (feet 1.9, floor 0.7: MuJoCo takes the larger)
  contact_timeconst_s: null
sim:
  timestep_s: null           # the model's own step (2 ms, RK4): the provenance says so
  fall_height_m: 0.7         # a fall: the torso below 0.7 m (Gymnasium's own "healthy" range starts at 0.8 m)
heel_strike:                 # thresholds scaled from the 5-link's (1.8 N and 0.2 N of ~25 N) to a 232 N robot;
                             # the air and dead times searched (a 1 m leg's heel bounces longer than a 0.2 m one's)
  on_threshold_n: 15.0
  off_threshold_n: 2.0
  min_air_s: 0.05985092050819326
  refractory_s: 0.14441691145658286
sweep:                       # the push range scales with the robot: 20 N is 0.8 of the 5-link's weight; here
  force_max_n: 200.0         # 200 N = 0.86 body weights (the sweep's summary gives both)
  coarse_step_n: 20.0
  resolution_n: 1.0
pd:                          # torque motors: the controller's PD, tau = kp (y - q) + kd (dy/dt - dq/dt), clipped
                             # at the motors' 100 N m (searched: stiff hips, a knee that rests on its limit, a
                             # compliant ankle)
  kp_hip: 900.865944405015
  kd_hip: 3.9235712093127812
  kp_knee: 197.5295458743559
  kd_knee: 3.8926488435708584
  kp_ankle: 18.03527540930423
  kd_ankle: 9.671698065506945
cpg:
  omega0_rad_s: 6.051495350203951   # searched; the demonstration's own is 5.3 rad/s (1.19 s); eq 18 adapts it to
                             # this robot's own step period (about 0.5 s at 1 m/s; not the 5-link's 0.387 s)
  amplitude_r0: 1.3124908262427397 # longer strides than the paper's r0 0.7 (the legs reach ahead only so far)
  hip_offset_rad: -0.322542332955057       # the hip range ends at 0: the trajectory below it (searched)
  knee_offset_rad: 0.07812630142757658 # the stance knee rests on its 0 limit (the start warns of it: by design)
  ankle_offset_rad: 0.3
  reference_gain: 2.5223396030766914
  coupling_gain: 1.9310708648864954
first_step:                  # the torso leans back so that the front leg can stand ahead (hips <= 0)
  torso_pitch_rad: -0.28865972518995253
  front_hip_rad: -0.2613820552868885
  front_knee_rad: 0.2797592757690415
  rear_hip_rad: -0.7757747158653571
  rear_knee_rad: 0.04555581529484257
  shift_front_hip_rad: -0.6
  shift_rear_hip_rad: -0.244985688499438
  shift_rear_knee_rad: 0.36533930561404104
  shift_s: 0.1583050221129951
  swing_s: 0.24713453174794536
  swing_knee_rad: 0.40144119947302803
  settle_s: 0.06545817604787085
