# What the assumptions the paper leaves open do to its numbers, one at a time around the defaults.
#   biped study configs/studies/assumptions.yaml --out results/reproduce/assumptions
# A coarse push grid (0.5 rad) keeps it under 10 minutes on 2 cores; the gait is warmed up
# 40 s (omega converged to 0.3%) for the walk and for the pushes.
# The values are centred on the defaults of issue 26 (boom mass_x 1.6 kg, torso com_z -0.005 m, foot radius 0.025 m,
# hip kp 5, knee kp 13; the former design varied them around the former defaults, now configs/push_fit.yaml, where
# 1.6 kg was a variation and hip kp 7-9, knee kp 6-8.5 around 7.5 / 7.1). Measured on the defaults with
#   biped study configs/studies/assumptions.yaml --workers 2 --out /tmp/downstream/assumptions
#   (25 points, 20 walks and 20 sweeps; 4 min 03 s wall on 2 loaded cores)
# base: period 0.394 s, omega 8.03 rad/s, forward with resetting 3.00 / 1.38 N (max/min 2.2), backward 1.31 / 0.81 N,
#   without resetting forward 0.88 N at phi = 1.1; D = 0.765. Resetting tolerates more at all 13 phases, both ways,
#   at every point that walks (20 of 20).
# - Falls (no pushes): boom pitch spring (10 Nm/rad to the world) at 1.3 s, locked at 1.05 s (the defaults' silent
#   values are the free boom's: biped variants' locked variant falls the same way); alpha 0.1 / 0.25 / 0.8 at
#   18.1 / 8.6 / 1.8 s (only eq 17 without offset walks on the free boom; see gains.yaml).
# - Two gaits: six of the fourteen model changes walk but jump to a fast gait, step 0.28-0.32 s (omega 10.1-11.3
#   rad/s, 17-28 % off the paper's 0.387 s) with pushes 1.5-2x larger (D 0.44-0.57): boom mass_x 2.0 kg (0.320 s),
#   torso com_z -0.015 m (0.277 s), foot radius 0.04 m (0.298 s), contact 2 ms (0.301 s), friction 0.6 (0.299 s),
#   hip kp 4 (0.303 s); knee kp 10 lies between (0.345 s, D 0.52). The others stay near the defaults' gait:
#   mass_x 1.2 kg 0.402 s (D 0.88), foot radius 0.02 m (the former point foot) 0.402 s (D 0.81), contact 8 ms 0.425 s
#   (D 0.67), friction 1.5 0.409 s (D 0.75), hip kp 6 0.395 s (forward max 3.69 N, D 0.59), knee kp 16 0.378 s (D
#   0.82); com_z +0.005 m (at the hip axis) slows to 0.492 s (omega 6.39, D 0.80).
# - The survival criterion leaves the forward pushes with resetting as they are (3.00 / 1.38 N) and moves the
#   backward ones: min_progress 0.1 / 0.2 / 0.4 m give backward max 1.63 / 1.44 / 1.00 N (0.3: 1.31), D 0.74 / 0.75 /
#   0.81; judge 1.5 / 3 s give 1.69 / 1.06 N and forward without resetting at 1.1 1.06 / 0.83 N, D 0.69 / 0.81.
name: assumptions
description: boom pitch (spring, locked) and effective mass, torso centre of mass, foot radius, survival criterion, contact softness, foot friction, reset offset alpha and PD gains, one at a time around the defaults
base:
  sim.duration_s: 40
  sim.log_every: 20
  sweep.warmup_s: 40
  sweep.phase_step_rad: 0.5
stages: [walk, sweep]
design:
  kind: one_at_a_time
  keys:
    robot.boom.pitch: [spring, locked]               # default free (spring: 10 Nm/rad, 0.5 Nms/rad to the world)
    robot.boom.mass_x_kg: [1.2, 2.0]                 # default 1.6 kg (-+25 %)
    robot.torso.com_z_m: [-0.015, 0.005]             # default -0.005 m (5 mm below the hip axis; -+1 cm)
    robot.foot_radius_m: [0.02, 0.04]                # default 0.025 m (0.02: the model's own sphere, the former point foot)
    sweep.min_progress_m: [0.1, 0.2, 0.4]            # default 0.3 m (survival criterion)
    sweep.judge_s: [1.5, 3.0]                        # default 2 s (survival criterion)
    robot.contact_timeconst_s: [0.002, 0.008]        # default 0.004 s
    robot.foot_friction: [0.6, 1.5]                  # default 1.0
    cpg.reset_offset_rad: [0.1, 0.25, 0.8]           # default 0 (eq 17; paper's experiment: 0.8)
    pd.kp_hip: [4.0, 6.0]                            # default 5.0 Nm/rad (-+20 %)
    pd.kp_knee: [10.0, 16.0]                         # default 13.0 Nm/rad (about -+23 %)
