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
# Every value below is ours (the paper has neither this robot nor any of them), found by a random search of
# walks from seeds 1-2 (see the README's Walker2d section); keys not listed are the defaults (configs/default.yaml):
# the paper's eq 17 without offset, eq 18 adaptation with K = 0.5, r0 and the heel-strike logic.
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
heel_strike:                 # thresholds scaled from the 5-link's (1.8 N and 0.2 N of ~25 N) to a 232 N robot
  on_threshold_n: 15.0
  off_threshold_n: 2.0
sweep:                       # the push range scales with the robot: 20 N is 0.8 of the 5-link's weight; here
  force_max_n: 200.0         # 200 N = 0.86 body weights (the sweep's summary gives both)
  coarse_step_n: 20.0
  resolution_n: 1.0
pd:                          # torque motors: the controller's PD, tau = kp (y - q) + kd (dy/dt - dq/dt) (searched)
  kp_hip: 172.563
  kd_hip: 2.089
  kp_knee: 40.686
  kd_knee: 1.348
  kp_ankle: 7.316
  kd_ankle: 7.275
cpg:
  omega0_rad_s: 5.184        # the demonstration's own period is 1.19 s (5.3 rad/s); a 1 m leg swings ~1.6 times
                             # slower than the 5-link's 0.2 m one: its step period is its own, not the paper's
  amplitude_r0: 0.969
  hip_offset_rad: -0.2       # the hip range ends at 0: the trajectory below it (searched)
  knee_offset_rad: 0.0
  ankle_offset_rad: 0.299
  reference_gain: 5.631
  coupling_gain: 1.253
first_step:                  # the torso leans back so that the front leg can stand ahead (hips <= 0)
  torso_pitch_rad: -0.084
  front_hip_rad: -0.278
  front_knee_rad: 0.016
  rear_hip_rad: -0.8
  rear_knee_rad: 0.136
  shift_front_hip_rad: -0.519
  shift_rear_hip_rad: -0.225
  shift_rear_knee_rad: 0.445
  shift_s: 0.207
  swing_s: 0.14
  swing_knee_rad: 0.559
  settle_s: 0.196
