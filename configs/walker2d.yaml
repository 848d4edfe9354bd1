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
# bounce that reset the phase again; 6 of 10 seeds over 60 s). A second search (2026-12-23, about 2,500 walks,
# seeds 1-10, scored on survival and regular step periods) with heel_strike.alternate on walked the bundled demo
# only (see "The former values" below). The cpg and pd values below are a third search's (2026-12-24, walkmot:
# about 1,900 walks of 940 points, mutations on the grid from the second's values, scored on BOTH recordings, the bundled demo
# and the OpenSim subject01 .mot, seeds 1-2 over 20 s), with the learned patterns normalised to one range per
# joint kind (cpg.<kind>_range_rad) and eq 20's reset offset, then the best checked for omega settling (the sweep's warm-up); the first
# step is the second search's. Keys not
# listed are the defaults (configs/default.yaml): must_lead on.
# Measured (2026-12-24; biped walk --config walker2d.yaml --duration 60 --set seed=N, and for the .mot
# biped learn --demo ../shared/data/opensim-subject01/subject01_walk1_ik.mot, then --weights):
#   bundled demo, seeds 0-10, 60 s: all walk, 93 steps, 1.35-1.37 m/s, omega 4.4 -> 5.70-5.81 rad/s at the end
#   (it rises for about 60 s, then wanders: 5.56-5.83 at 60-150 s from seed 2, which walks 150 s), the steps
#   irregular (0.42-0.70 s over the last 20, step-period cv 0.16: not period-one); seeds 1-40 over 20 s: 40 of 40.
#   OpenSim .mot, seeds 0-10, 60 s: all walk, 82 steps, 1.12 m/s, omega -> 4.58 rad/s (settled), steps
#   0.678-0.694 s, cv 0.02; seeds 1-40 over 20 s: 40 of 40. The CPG starts at the right heel strike, 3.46-3.47 s,
#   after a 3 s stand. init_noise_rad 0.04 (twice), seeds 1-10, 20 s: 10 of 10 for both.
#   Each value one grid step either way about the search's point (hip offset -0.28, the rest as below; 36
#   neighbours, both recordings, seeds 1-3, 20 s): 34 walk all 6 (hip offset -0.30, chosen here, among them: at
#   -0.28 the hip's top was 0.01 rad beyond its 0 limit); pd.kd_ankle 7 loses two of the .mot's (8.0, 9.6 s),
#   reset offset 0.5 all three (4.8-5.8 s).
#   Variants (seeds 1-10, 60 s; bundled demo / .mot): K 0.2: 10 / 10 walk; K 0.5: 0 / 10 (18.9-37.6 s); K 0.8:
#   0 / 0 (11.3-14.7 s; 12.3-22.9 s); without eq 18: 10 / 10; without phase resetting (and eq 18): 10 / 10 (cv
#   0.03-0.06 / 0.07); eq 17 without offset (alpha 0): 1 / 0 (14.0-21.5 s; the .mot at 5.1-5.7 s); the recordings'
#   own ranges (cpg.<kind>_range_rad null): 10 / 0 (3.97 s). So phase resetting is not needed to walk on these
#   values (unlike the paper's 5-link), and with it the bundled demo's steps are less regular.
#   Another point of the same search (K 0.05, omega0 4.5, r0 1.4, ranges 0.4/0.86/0.82, its other values near these)
#   walked both recordings from seeds 0-10 over 60 s with equal steps (cv 0.02-0.04), but its omega still crept
#   0.95 % per 20 steps after 150 s (the strikes 0.05 rad before the reset's phase: each reset shortened the step),
#   so the sweep's warm-up never converged; with the values below the sweep, the stumble and the report run.
# Why the .mot's weights fell on the former values (walkmot, 2026-12-24): its learned hip swings 1.6x and its knee
# 1.2x the bundled demo's, its ankle 0.56x (peak-to-peak 0.76, 1.22, 0.39 rad against 0.48, 1.03, 0.69; the shapes
# alike: correlation 0.99, 0.99, 0.92), so the same r0 and offsets gave another gait. After the hand-over (3.44 s)
# the body did not vault over the new stance foot: its forward speed fell from 1.7 to 0 m/s in 0.2 s (the bundled
# demo's kept 0.10 m/s at its lowest), then backwards, the centre of mass 13-33 cm behind the stance foot, the torso
# pitched back from -0.5 to -1.2 rad (the fall) while the stance hip went on extending. The former gait was as
# fragile for the bundled demo: its own knee pattern 0.9x or 1.1x, or its ankle's 0.95x, fell at 5.3-12.2 s (seeds
# 1-3), and each of the .mot's three joint patterns put into the bundled demo's weights fell (4.2-7.0 s); it
# limped (left steps 0.90 s, right 0.63 s, the strikes 0.45 rad early and 0.65 rad late against the CPG), and its
# swing foot scraped the ground 124-148 ms of every right stance. The values below keep 0.4-1.4 m/s at
# their slowest in a step, the swing foot clear (0-4 ms of contact in a step).
# The former values (second search; cpg omega0 4.3, r0 1.15, offsets hip -0.42, knee 0.08, ankle 0.26, reference
# gain 1.8, coupling 1.3, K 0.1, eq 17 without offset, the recordings' own ranges; pd kp/kd hip 900/36, knee
# 230/16, ankle 30/9.5), measured the same way: seeds 0-10 walked 60 s, 74 steps, 0.77 m/s, omega 4.18-4.19 rad/s,
# limping as above, step-period cv 0.18; seeds 1-40 over 20 s: 40 of 40.
# The former first step (stand on the front foot alone, the centre of mass 1.8 cm behind its heel end, tipping back
# from t = 0) walked seeds 1, 2, 4-10 and lost seed 3 at 1.69 s: its basin was thinner than the perturbation
# (sim.init_noise_rad 0.02): seed 0's posture with only the front hip moved +-0.02 rad fell (+0.02: 2.7 s; -0.04:
# 2.8 s) and the other joints' +-0.04 did not matter but the front knee's -0.04; the torso's pitch at the swing's
# end moved 1.7 rad per rad of front hip, and the walking seeds struck first at 0.66-0.70 s with the centre of mass
# 20-24 cm ahead of the left foot (the gait's own strike: 19-20 cm), seed 3 at 0.79 s with 8 cm (a step of 0.34 m,
# not 0.56-0.64 m). The first step below stands still first instead: its state when the shift begins no longer
# depends on the seed, and the hand-over strike is near the gait's own (seeds 0 and 3: pitch -0.65, the centre of
# mass 24 cm ahead of the left foot and 30 cm behind the right one; the gait's: -0.48, 20 and 36 cm). Twice the
# perturbation (init_noise_rad 0.04, seeds 1-10, 20 s): 8 of 10 walk (3 and 9 fall at 4.6 and 7.0 s; the former
# first step: 4 of 10; with 0.01: 9 of 10, seed 3 still falls).
# Tried before it (walker5): longer settles of the former posture (0.3 s: 3 of 10; 0.6-1.0 s: none), 600 random
# scripts from double support (none), mode trajectory (189: 1.5-2.9 s on every seed), ~1,700 mutations of the
# former script (at most 9 of 10, never seed 3 with all others). On the way: K = 0.25 with hip offset -0.38 walked 8
# of 10 over 20 s but drifted (omega 4.05 -> 5.5 rad/s, 0.74 -> 0.98 m/s over 45 s) and fell at 26-59 s.
# On the former values (seeds 1-10, 60 s): K 0.15 and 0.2 walked 10 of 10, K 0.05 9 (one fell at 7.1 s), K 0.5 and
# 0.8 fell at 14.2-17.7 and 5.5-11.0 s; without eq 18 9 of 10 (one fell at 6.9 s); without phase resetting (and
# eq 18) every seed fell at 6.0-8.4 s.
# The OpenSim subject01 .mot's weights on the former values did not walk: 1.2-2.7 s (also with r0 0.8-0.9, and with
# cpg.hip_amplitude 0.6, knee_amplitude 0.85, ankle_amplitude 1.8: 1.9-3.8 s); a search of its own with K = 0.25
# (amplitudes 0.6/0.5/2.0) walked 8 of 10 over 20 s and 0 of 10 over 60 s (the same drift, 22-27 s); with the
# first step below every seed fell at 4.03-4.04 s, 0.6 s after the hand-over (3.44 s); with the bundled demo's
# ranges (amplitudes 0.63/0.84/1.78) at 5.3-6.1 s, and a search on the former values with them (600 walks) did not
# find both recordings walking 20 s.
# The swing leg's pendulum frequency (the paper's omega -> "natural frequency of the swing leg"), from the model:
# 10.0 kg, centre of mass 0.59 m below the hip, 4.6 kg m^2 about it: 3.5 rad/s (a step of 0.89 s); omega0 3.5
# falls at 2.5-3.3 s on the K = 0.25 values.
seed: 2                      # a seed from which this config walks 60 s (see above): the walk, the sweep's
                             # warm-up and the analyses start from it (seeds 0-10 walk)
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
  kp_hip: 1000  # stiff: the stance hip holds the torso on the stance leg (the torso has no other actuator)
  kd_hip: 38  # damps the light torso on the stance hip (kd 1 left it ringing; searched 0.1-50)
  kp_knee: 190  # the stance knee rests on its 0 limit, the swing knee follows the demonstration loosely
  kd_knee: 26
  kp_ankle: 24  # compliant: the flat foot rolls under the ankle like a point foot (searched 1-500)
  kd_ankle: 8.0
cpg:
  omega0_rad_s: 4.4   # searched 3-7: between the swing leg's pendulum (3.5 rad/s, from the model) and the
                             # demonstrations' own 5.3 and 5.1 rad/s (1.19 s, 1.22 s); eq 18 adapts it to
                             # this robot's own step period (0.55-0.69 s; not the 5-link's 0.387 s)
  amplitude_r0: 1.45  # longer strides than the paper's r0 0.7, on the normalised ranges below
  # the learned patterns normalised first (cpg.<kind>_range_rad, ours): peak-to-peak at r = 1, whatever the
  # recording's own (the bundled demo's hip 0.48, knee 1.03, ankle 0.69 rad; the OpenSim subject01 .mot's 0.76,
  # 1.22, 0.39): two people's (and two methods') swings would otherwise set two robots' gaits
  hip_range_rad: 0.48        # x r0: 0.70 rad of hip swing, its top 0.01 rad below the hip's 0 limit
  knee_range_rad: 1.02       # x r0: 1.48 rad (the knee's last part beyond its 0 limit: on the limit)
  ankle_range_rad: 0.76      # x r0: 1.10 rad (beyond the ankle's 45 deg at the top: the start warns)
  hip_offset_rad: -0.3        # the hip range ends at 0: the trajectory below it (searched -0.8 to -0.1; -0.28 took
                             # the top 0.01 rad beyond)
  knee_offset_rad: 0.02 # the stance knee rests on its 0 limit (the start warns of it: by design)
  ankle_offset_rad: 0.28  # dorsiflexed against the demonstrations' means (-0.075, +0.095 rad) (searched -0.2-0.6)
  reference_gain: 0.9  # searched 0.3-10 (the 5-link's 11.4): the limb oscillators follow phi_ref loosely
  coupling_gain: 1.0         # searched 0.3-10 (the 5-link's 2.5)
  adaptation_gain: 0.15      # K of eq 18 (the paper's Fig. 5: 0.2-0.8): omega settles in about 60 s (see Measured);
                             # with K 0.05 (walking as well) it still crept 0.95 % per 20 steps after 150 s, so the
                             # sweep's warm-up never converged
  reset_offset_rad: 0.6      # alpha of eq 20 (the paper's robot: 0.8 rad; its simulation: 0): phi_ref <- phi_robot
                             # + 0.6 at each heel strike; the CPG starts at pi + 0.6 (the first step hands over there).
                             # With 0 the .mot's weights fall at 5.2-6.0 s (see Measured)
first_step:                  # a statically stable start (issue 27; every value ours, searched on the grid): the robot
                             # stands on the front foot alone, flat, its centre of mass over the sole (8 cm ahead of
                             # the heel end, 12 cm behind the toe end: mj_forward's subtree_com), the rear foot up,
                             # on first-step ankles stiff enough to hold it (kp 1000 against m g h ~ 210 N m/rad);
                             # the settle lets every seed's perturbed posture come to rest in the same state (torso
                             # pitch -0.46 rad at 3 s on seeds 0-10, seed 3 -0.463), then the ankles turn to
                             # the gait's compliant pd gains and the body rolls forward over the front foot while the
                             # rear leg swings into the CPG's hand-over posture
  torso_pitch_rad: -0.36     # leaning back (hips <= 0); standing, the PD's error under the weight sags it to -0.46
  front_hip_rad: -0.58       # -0.54 (the centre of mass 4 cm ahead of the heel end) let seed 9 tip back in the settle (former pd gains)
  front_knee_rad: 0.1
  rear_hip_rad: -0.86        # the rear foot up, behind
  rear_knee_rad: 0.28
  settle_s: 3.0              # stand still: the seeds' transients die out (the slowest, seed 3: 0.03 rad/s at 3 s)
  kp_ankle: 1000             # the first step's ankles (ours): stiff through the settle (the flat foot holds the body)
  kd_ankle: 40               # 80 or more leaves the stance ringing (pitch rate +-0.35 rad/s at 3 s)
  ankle_gains_until: shift   # from the shift on the gait's compliant ankles (kp 30): the body tips forward over them
  shift_front_hip_rad: -0.82
  shift_rear_hip_rad: -0.06
  shift_rear_knee_rad: 0.8
  shift_s: 0.36
  swing_s: 0.06              # short: the swing ends (3.42 s) before the right heel strikes (3.46 s), so the CPG
                             # takes over from its own hand-over posture (phi_ref = pi + 0.6) without a jump (former
                             # values: a 0.16 s swing ended after its strike, the right knee's reference jumped 0.79 rad)
  swing_knee_rad: 1.4        # the swing foot's clearance (former values, seeds 1-40, 20 s: 1.0 walks 23, 1.2 and 1.4 40, 1.6 38)
