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
# and lean to 0.02 rad, times to 0.01 s, gains to 2 digits). A first search (about 750 walks from seeds 1-10,
# then 200 of the first step and the detector) found a gait that leaned on heel bounces (about 1 strike in 4 a
# bounce that reset the phase again; 6 of 10 seeds over 60 s). The values below are a second search's (2026-12-23,
# about 2,500 walks, seeds 1-10, mutations of the best on the grid, scored on survival and regular step periods)
# with heel_strike.alternate on, each marked below with why. Keys not listed are the defaults
# (configs/default.yaml): eq 17 without offset, must_lead on.
# Measured (biped walk --config walker2d.yaml --duration 60 --set seed=N): seeds 1, 2, 4-10 walk 60 s, 78 steps,
# 0.77 m/s, omega 4.19 rad/s at the end on every seed; the stride is regular but the steps are not equal: it
# limps, left steps 0.905 s, right 0.629 s (std 0.005 s each over the last 38), step-period cv 0.18. NOT YET EVERY
# SEED: seed 3 falls at 1.69 s in its first step (its perturbation: the front hip +0.04 rad, the front knee
# -0.05 rad); first steps that walk seed 3 (11 of 170 tried) fall from the others at 1.0-4.8 s. Why the basin is
# thin (measured 2026-12-23/24): the initial posture stands on the front foot alone (the rear foot 0.18 m up), the
# centre of mass 1.8 cm behind the front sole's heel end, so it tips back from t = 0; the PD restores the perturbed
# joint angles within 0.1 s, but with the front foot planted the error goes into the torso's pitch, which no motor
# holds (seed 3's front hip +0.04 puts the front foot 6 cm further ahead: pitch rate -0.88 rad/s at 0.11 s against
# seed 0's -0.54), and the script, feed-forward, meets another state on each seed. Seed 3's first CPG step: the left
# swing foot lands at 1.25 s 8.5 cm behind the right one (must_lead: no strike), stays and the torso pitches over.
# A longer settle does not settle (0.3 s: 3 of 10 walk; 0.6 and 1.0 s: none); there is no statically stable start
# to settle in: on one foot the compliant ankle (kp 30) does not hold the body (a centred foot, front hip -0.4, falls
# within 1.4 s), in double support (the rear toe down, rear ankle -0.3) the perturbed feet's spacing stays and the
# seeds still differ; 600 random scripts from double support walked none (seed 3, 6 s); mode trajectory (189 of
# settle_s/step_s/lean_gain) falls at 1.5-2.9 s on every seed alike; local mutations of the script below (57), front
# hip x settle (48), pitch x settle (30): at most 9 of seeds 1-10 over 6 s, seed 3 never with all others. On the way:
# K = 0.25 with hip offset -0.38 walked 8 of 10 over 20 s but drifted (omega 4.05 -> 5.5 rad/s, 0.74 -> 0.98 m/s
# over 45 s) and fell at 26-59 s; the annealed K of Sec. 6 (K0 0.05-0.5) falls sooner.
# On these values (seeds 1-10, 60 s): K 0.05 and 0.15-0.2 walk 9 and 8 of 10 (K 0.2 loses seed 2 at 2.8 s, so
# reproduce's Fig. 5 walks, K 0.2/0.5/0.8 from seed 2, fall at 2.6-2.8 s); without eq 18 9 of 10; without
# phase resetting (and eq 18) every seed falls at 3.3-4.2 s.
# The OpenSim subject01 .mot's weights (its hip swing 1.6x, its ankle's 0.56x the bundled demo's) did not walk:
# 1.2-2.7 s on the former values (also with r0 0.8-0.9, and with cpg.hip_amplitude 0.6, knee_amplitude 0.85,
# ankle_amplitude 1.8: 1.9-3.8 s); a search of its own with K = 0.25 (amplitudes 0.6/0.5/2.0) walked 8 of 10 over
# 20 s and 0 of 10 over 60 s (the same drift, 22-27 s); on these values 1.6-2.5 s (with 0.6/0.85/1.8: 1.9-5.7 s;
# hip 0.5-0.7 x knee 0.7-1.0 x ankle 1.0-1.8 x omega0 4.3/5.0, 72 points: at most 1 of seeds 1-3 walks 8 s).
# The swing leg's pendulum frequency (the paper's omega -> "natural frequency of the swing leg"), from the model:
# 10.0 kg, centre of mass 0.59 m below the hip, 4.6 kg m^2 about it: 3.5 rad/s (a step of 0.89 s); omega0 3.5
# falls at 2.5-3.3 s on the K = 0.25 values.
seed: 2                      # a seed from which this config walks 60 s (see above): the walk, the sweep's
                             # warm-up and the analyses start from it (seed 0 walks too; seed 3 falls)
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
  on_threshold_n: 18.0
  off_threshold_n: 2.0
  min_air_s: 0.03            # searched 0.0-0.15
  refractory_s: 0.02         # searched 0.02-0.4: short, since alternate (below) refuses a bounce of the same heel
  alternate: true            # a leg's strike counts only after the other's (ours): a regular gait, each strike
                             # resets the phase once (off, the former values leaned on heel bounces, 1 in 4)
sweep:                       # the push range scales with the robot: 20 N is 0.8 of the 5-link's weight; here
  force_max_n: 200.0         # 200 N = 0.86 body weights (the sweep's summary gives both)
  coarse_step_n: 20.0
  resolution_n: 1.0
pd:                          # torque motors: the controller's PD, tau = kp (y - q) + kd (dy/dt - dq/dt), clipped
                             # at the motors' 100 N m (searched: stiff hips, a knee that rests on its limit, a
                             # compliant ankle)
  kp_hip: 900  # stiff: the stance hip holds the torso on the stance leg (the torso has no other actuator)
  kd_hip: 36  # damps the light torso on the stance hip (kd 1 left it ringing; searched 0.1-50)
  kp_knee: 230  # the stance knee rests on its 0 limit, the swing knee follows the demonstration
  kd_knee: 16
  kp_ankle: 30  # compliant: the flat foot rolls under the ankle like a point foot (searched 1-500; 60 falls)
  kd_ankle: 9.5
cpg:
  omega0_rad_s: 4.3   # searched 3-9: between the swing leg's pendulum (3.5 rad/s, from the model) and the
                             # demonstration's own 5.3 rad/s (1.19 s); eq 18 adapts it to
                             # this robot's own step period (0.77 s at 0.77 m/s; not the 5-link's 0.387 s)
  amplitude_r0: 1.15 # longer strides than the paper's r0 0.7 (the legs reach ahead only so far)
  hip_offset_rad: -0.42       # the hip range ends at 0: the trajectory below it (searched -0.8-0)
  knee_offset_rad: 0.08 # the stance knee rests on its 0 limit (the start warns of it: by design)
  ankle_offset_rad: 0.26  # dorsiflexed against the demonstration's mean (-0.075 rad) (searched -0.2-0.6)
  reference_gain: 1.8  # searched 0.3-20 (the 5-link's 11.4): the limb oscillators follow phi_ref loosely
  coupling_gain: 1.3         # searched 0.3-10 (the 5-link's 2.5)
  adaptation_gain: 0.1       # K of eq 18 (the paper's Fig. 5: 0.2-0.8): with 0.25 the gait drifted (omega 4.05
                             # -> 5.5 rad/s over 45 s) and fell; the annealed K of Sec. 6 falls sooner
first_step:                  # the torso leans back so that the front leg can stand ahead (hips <= 0); every
                             # angle and time searched on the grid (the rear leg starts far behind, -0.76 rad)
  torso_pitch_rad: -0.26
  front_hip_rad: -0.26
  front_knee_rad: 0.26
  rear_hip_rad: -0.76
  rear_knee_rad: 0.28
  shift_front_hip_rad: -0.66
  shift_rear_hip_rad: -0.16
  shift_rear_knee_rad: 0.72
  shift_s: 0.12
  swing_s: 0.18
  swing_knee_rad: 0.4
  settle_s: 0.11
