# Issue 17: the search for the paper's controller on the paper's boom - torso pitch free (the boom
# only keeps the sagittal plane) and phase resetting by eq 17 without offset (alpha = 0) - over the
# silent parameters: the torso's mass distribution, the boom's effective masses and bearing, the PD
# gains, kappa, the reference coupling, the hip offset and the first step. This file is the search's
# random stage (uniform / log-uniform draws over the bounds below, 30 s walks from seed 0):
#   biped study configs/studies/free_pitch.yaml --workers 1 --out results/free_pitch
# Stages 2 and 3 (research/search.py, stage2.py, stage3.py on the robot-research branch) mutate
# the walkers: stage 2 minimises D over a 0.5 rad push grid (period within 3% of 0.387 s), stage 3
# searches first_step.* and heel_strike.* for a start that survives every seed.
#
# The map (measured 2026-12-17 on this branch; walks are 30 s unless said):
# - Former defaults with free pitch: every walk falls in the first step (0.7-1.2 s: the torso pitches
#   back as the front hip extends); torso com_z 0.05 / 0 / -0.05 m, inertia 0.02 kg m^2 and boom masses
#   of 2 kg, alone or together, all fall there too. A walking spring-boom gait whose spring is ramped
#   out over 3 s falls within 3 s. The spring boom is an island: alpha 0 falls at 10 Nm/rad (17 s);
#   alpha 0.25 walks at 10 and 7 Nm/rad and falls at 5, 3, 2, 1.
# - Search A (these bounds; 25% uniform draws, 75% mutations of the 20 best): 857 walks, the first
#   walker at walk 259; 72 walk from seed 0, 8 from seeds 0-3. All walkers: com_z 0.041-0.05 m,
#   com_x 0.022-0.024 m, inertia 0.017-0.021 kg m^2, boom masses 1.9-2.4 kg (x), 1.4-2.0 kg (z),
#   bearing friction 0.017-0.024 Nm, hip kp 5.6-7.5 / kd 0.16-0.19, knee kp 7.9-11 / kd 0.02-0.027,
#   hip offset -0.04..-0.006 rad, kappa 1.55-1.67, reference coupling 2.3-2.7; period 0.37-0.46 s.
# - Search B (com_z at or below the hip, <= 0; from A's best): 519 walks, 48 walk from seed 0, 31 from
#   seeds 0-3: com_z -0.015..0, com_x 0.013-0.017, inertia 0.013-0.027, boom 1.5-1.9 kg (x) and
#   0.6-1.4 kg (z), bearing 0.010-0.022 Nm, hip kp 4.4-7.7, knee kp 4.9-9.6, hip offset -0.12..0.04,
#   kappa 0.7-4.8, reference coupling 4.4-6.9; period 0.33-0.43 s.
# - Stage 2 (D on a 0.5 rad push grid, period within 3%): 144 walks, 35 scored, D 0.25-0.40.
# - Stage 3 (first step and heel-strike detector, gait fixed): about 900 candidates; the best start
#   walks from 29 of seeds 0-30 (seed 6 and 21 fall in the first step; others trade seed 6 for 9).
# - Around the defaults, one key at a time (free_pitch_map.yaml, 60 s, seeds 1-3): no walk without
#   the boom's mass (mass_x 0 and 0.5 kg fall at 2-3 s; 1.0-2.0 kg walk, period 0.384-0.376 s);
#   mass_z 0-1.3 kg walks (period 0.359-0.389 s), 2.0 falls; bearing friction 0-0.04 Nm: no effect;
#   the torso's centre of mass is a narrow point: com_z -0.04, -0.02, 0, +0.02, +0.05 and com_x 0,
#   0.005, 0.02 all fall (2-5 s); inertia 0.004 falls, 0.01 walks 2/3, 0.03 walks (0.418 s); hip kp
#   sets the period (6: 0.425 s, 10: 0.358 s); hip offset -0.3..0 walks, +0.186 (the former) falls;
#   kappa 0.8-3 and reference coupling 5-20 walk with the same period; alpha 0.1 and 0.25 fall (2.2 s);
#   pitch spring or locked fall in the first step (it is tuned for free pitch).
# measured around the former defaults (before issue 26 chose the robustness search's point): kept on them
config: ../push_fit.yaml
name: free_pitch
description: random stage of the issue-17 search - free boom pitch, alpha = 0, the silent parameters drawn over their bounds
base:
  robot.boom.pitch: free
  cpg.reset_offset_rad: 0.0
  sim.duration_s: 30
  sim.log_every: 20
stages: [walk]
walk_files: summary
design:
  kind: random
  n: 800
  seed: 1
  bounds:
    robot.torso.com_z_m: [-0.08, 0.05]
    robot.torso.com_x_m: [-0.03, 0.03]
    robot.torso.inertia_kgm2: [0.002, 0.03]
    robot.boom.mass_x_kg: [0.0, 3.0]
    robot.boom.mass_z_kg: [0.0, 3.0]
    robot.boom.bearing_friction_nm: [0.0, 0.03]
    robot.boom.bearing_damping: [0.0, 0.05]
    pd.kp_hip: [3.0, 30.0]
    pd.kd_hip: [0.03, 0.8]
    pd.kp_knee: [4.0, 40.0]
    pd.kd_knee: [0.02, 0.5]
    cpg.hip_offset_rad: [-0.2, 0.4]
    cpg.coupling_gain: [0.3, 8.0]
    cpg.reference_gain: [1.0, 30.0]
    first_step.front_hip_rad: [-0.1, 0.35]
    first_step.front_knee_rad: [0.0, 0.3]
    first_step.rear_hip_rad: [-0.35, 0.05]
    first_step.rear_knee_rad: [0.0, 0.3]
    first_step.shift_front_hip_rad: [-0.4, 0.2]
    first_step.shift_rear_hip_rad: [-0.4, 0.1]
    first_step.shift_rear_knee_rad: [0.2, 1.0]
    first_step.shift_s: [0.1, 0.5]
    first_step.swing_s: [0.06, 0.35]
    first_step.swing_knee_rad: [0.2, 1.2]
  log: [robot.torso.inertia_kgm2, pd.kp_hip, pd.kd_hip, pd.kp_knee, pd.kd_knee, cpg.coupling_gain, cpg.reference_gain]
