# What the assumptions the paper leaves open do to its numbers, one at a time around the defaults.
#   biped study configs/studies/assumptions.yaml --out results/reproduce/assumptions
# A coarse push grid (0.5 rad) keeps it under 10 minutes on 2 cores; the gait is warmed up
# 40 s (omega converged to 0.3%) for the walk and for the pushes.
name: assumptions
description: boom pitch (spring, locked) and effective mass, torso centre of mass, survival criterion, contact softness, foot friction, reset offset alpha and PD gains, one at a time around the defaults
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
    robot.boom.mass_x_kg: [1.0, 1.6]                 # default 1.33 kg
    robot.torso.com_z_m: [-0.02, 0.01]               # default -0.006 m (at the hip axis)
    sweep.min_progress_m: [0.1, 0.2, 0.4]            # default 0.3 m (survival criterion)
    sweep.judge_s: [1.5, 3.0]                        # default 2 s (survival criterion)
    robot.contact_timeconst_s: [0.002, 0.008]        # default 0.004 s
    robot.foot_friction: [0.6, 1.5]                  # default 1.0
    cpg.reset_offset_rad: [0.1, 0.25, 0.8]           # default 0 (eq 17; paper's experiment: 0.8)
    pd.kp_hip: [7.0, 9.0]                            # default 7.5 Nm/rad
    pd.kp_knee: [6.0, 8.5]                           # default 7.1 Nm/rad
