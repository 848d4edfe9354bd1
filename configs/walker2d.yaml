# Gymnasium's Walker2d (issue 27): the model its users already have, read in place from the installed package
# (pip install bipedcli[gymnasium]; nothing of it is copied here). gymnasium 1.4.0's walker2d_v5.xml: rootx/rootz
# slides and a rooty hinge (no boom), thigh/leg/foot hinges per side about -y, hips and knees -150..0 deg,
# ankles -45..45 deg, torque motors gear 100 with ctrlrange -1..1 (100 N m), RK4 at 2 ms, a plane named "floor",
# density-based masses (23.7 kg: a 3.7 kg torso on 20 kg of legs; the paper's 5-link has a 1 kg torso on 0.96 kg
# of legs), 1.25 m tall, no contact sensors.
#   biped walk --config walker2d.yaml --duration 60 --set seed=N
#   biped reproduce --quick --config walker2d.yaml --out results/walker2d
# Measured on the model (not its documentation): thigh_joint < 0 swings the thigh BACK (extension), so the hip
# sign is +1 (flexion positive, as the paper's) and its range -150..0 deg allows no flexion ahead of the torso
# axis: the learned hip trajectory must stay below 0 (the hip offset, checked at start: a warning names the joint
# and by how much), and the legs reach ahead of the body only with the torso leaning back. leg_joint < 0 bends
# the knee (sign -1); foot_joint > 0 lifts the toe (dorsiflexion, sign +1).
# Every value below is ours (the paper has neither this robot nor any of them): round values (hips, knees, ankles
# and lean to 0.02 rad, times to 0.01 s, gains to 2 digits) found on 2026-12-23 by a random search (about 750
# walks from seeds 1-10, staged 4/12/30/60 s, mutations of the best on that grid, then 200 more of the first
# step and the detector alone) with the bundled
# demonstration's weights; each one marked below with why. Keys not listed are the defaults (configs/default.yaml):
# eq 17 without offset, eq 18 with K = 0.5, the paper's heel-strike rules (heel_strike.alternate off).
# NOT YET A GAIT FROM EVERY SEED: from seeds 1-10 over 60 s, seeds 2, 4, 6, 7, 8 and 10 walk; seeds 3, 1, 5 and 9 fall
# at 1.7, 6.3, 6.8 and 13.5 s. The gait is not period-one: step periods 0.4-0.8 s, and a heel that bounces
# (air time above min_air_s, after refractory_s) counts as a second strike of the same leg and resets the phase
# again (about 1 strike in 4 is one); with heel_strike.alternate on (such bounces refused) every seed falls at
# 1.7-2.9 s on these values. The OpenSim subject01 .mot's weights fall at 1.2-2.7 s from every seed (also with r0
# 0.8-0.9 for its 1.6 times larger hip swing; also scaled per joint kind to the bundled demo's swings with
# cpg.hip_amplitude 0.6, knee_amplitude 0.85, ankle_amplitude 1.8: 1.9-3.8 s).
# Measured in a second round (2026-12-23, about 2,000 walks of 20 s, seeds 1-10, mutations on the same grid; not
# adopted, these values are unchanged): with heel_strike.alternate on (a regular gait: every strike alternates)
# the search reached 8 of 10 seeds over 20 s (omega0 4.3, r0 1.15, hip offset -0.38, kd_hip 10, kd_knee 11,
# kp_ankle 30), but over 60 s only 1 of 10 walks (4 of seeds 11-20): the gait limps (left steps 0.94 s, right
# 0.60 s) and drifts (omega 4.05 -> 5.5 rad/s, 0.74 -> 0.98 m/s over 45 s) until it falls at 26-59 s (seeds 2
# and 3 at 2.8 and 1.7 s); the annealed K of Sec. 6 (K0 0.05-0.5) or K 0.1 fall sooner. The .mot, same rule, its
# own search (per-kind amplitudes 0.6/0.5/2.0): 8 of 10 over 20 s, 0 of 10 over 60 s (the same drift, 22-27 s).
# Seed 3 falls at 1.7 s in every one: its first step. Without the rule, 330 mutations of the values below walked
# no more seeds over 20 s. The swing leg's pendulum frequency (the paper's omega -> "natural frequency of the
# swing leg"), from the model: 10.0 kg, centre of mass 0.59 m below the hip, 4.6 kg m^2 about it: 3.5 rad/s (a
# step of 0.89 s); omega0 3.5 on the alternate-on values falls at 2.5-3.3 s, omega0 5.0 on these at 1.7-5.4 s.
seed: 2                      # a seed from which this config walks 60 s (see above): the walk, the sweep's
                             # warm-up and the analyses start from it (seeds 0 and 1 fall)
robot:
  foot_radius_m: null  # the former default, pinned (issue 26)
  model: gymnasium:envs/mujoco/assets/walker2d_v5.xml
  root: free                 # no boom: the model's own root joints and torso (no boom masses, no bearing)
  # the legs, left first (the right leg's oscillators run pi behind); the feet are the foot geoms, which get a
  # touch sensor of their own shape at build time (robot/feet.py)
  legs: "L: hip=thigh_left_joint knee=leg_left_joint ankle=foot_left_joint foot=foot_left_geom; R: hip=thigh_joint knee=leg_joint ankle=foot_joint foot=foot_geom"
  signs: {knee: -1}          # the model's knees flex negative (measured above); hips and ankles as the paper's
  foot_friction: null        # the model's own contact (feet 1.9, floor 0.7: MuJoCo takes the larger)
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
  timestep_s: null           # the model's own step (2 ms, RK4): the provenance says so
  fall_height_m: 0.7         # a fall: the torso below 0.7 m (Gymnasium's own "healthy" range starts at 0.8 m)
heel_strike:                 # thresholds scaled from the 5-link's (1.8 N and 0.2 N of ~25 N) to a 232 N robot;
                             # the air and dead times searched (a 1 m leg's heel bounces longer than a 0.2 m one's)
  on_threshold_n: 15.0
  off_threshold_n: 2.0
  min_air_s: 0.04            # searched 0.02-0.12
  refractory_s: 0.11         # searched 0.08-0.4 (a longer one suppresses a strike the first step needs)
sweep:                       # the push range scales with the robot: 20 N is 0.8 of the 5-link's weight; here
  force_max_n: 200.0         # 200 N = 0.86 body weights (the sweep's summary gives both)
  coarse_step_n: 20.0
  resolution_n: 1.0
pd:                          # torque motors: the controller's PD, tau = kp (y - q) + kd (dy/dt - dq/dt), clipped
                             # at the motors' 100 N m (searched: stiff hips, a knee that rests on its limit, a
                             # compliant ankle)
  kp_hip: 900  # stiff: the stance hip holds the torso on the stance leg (the torso has no other actuator)
  kd_hip: 1
  kp_knee: 220  # the stance knee rests on its 0 limit, the swing knee follows the demonstration
  kd_knee: 5
  kp_ankle: 20  # compliant (searched 5-300: the search kept it low)
  kd_ankle: 9.5
cpg:
  omega0_rad_s: 6.0   # searched; the demonstration's own is 5.3 rad/s (1.19 s); eq 18 adapts it to
                             # this robot's own step period (about 0.5 s at 1 m/s; not the 5-link's 0.387 s)
  amplitude_r0: 1.3 # longer strides than the paper's r0 0.7 (the legs reach ahead only so far)
  hip_offset_rad: -0.32       # the hip range ends at 0: the trajectory below it (searched)
  knee_offset_rad: 0.08 # the stance knee rests on its 0 limit (the start warns of it: by design)
  ankle_offset_rad: 0.3  # dorsiflexed against the demonstration's mean (-0.075 rad) (searched -0.2-0.6)
  reference_gain: 2.5  # searched 0.5-12 (the 5-link's 11.4): the limb oscillators follow phi_ref loosely
  coupling_gain: 2.0         # searched 0.5-6 (the 5-link's 2.5)
first_step:                  # the torso leans back so that the front leg can stand ahead (hips <= 0); every
                             # angle and time searched on the grid (the rear leg starts far behind, -0.72 rad)
  torso_pitch_rad: -0.26
  front_hip_rad: -0.24
  front_knee_rad: 0.24
  rear_hip_rad: -0.72
  rear_knee_rad: 0.0
  shift_front_hip_rad: -0.52
  shift_rear_hip_rad: -0.24
  shift_rear_knee_rad: 0.36
  shift_s: 0.15
  swing_s: 0.27
  swing_knee_rad: 0.46
  settle_s: 0.08
