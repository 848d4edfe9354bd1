# Issue 26 item 2: the search for a ROBUST paper robot - free boom pitch, eq 17 without offset (alpha = 0), no
# spring - over the silent parameters, on round values (a grid step per key: no six-digit parameters). This file is
# the search's random stage over the evolutionary search script (branch search, not in the package)
# walked / fell):
#   biped study configs/studies/robust_search.yaml --workers 2 --out results/robust_search
# The evolutionary stage (25% draws, 75% mutations of the 16 best, each candidate scored on a 20-condition screen:
# K 0.2 and the default walk 60 s entrained, the OpenSim csv/.mot recordings, the hardware settings, a stop, the
# seesaw, the torso's com +-1 cm, boom mass -25%, friction 1.2, 6 ms contact, knee kp +10%, fixed omega 6 and 8) is
#   (an evolutionary search script, branch search of this round, not in the package)
# and the full robustness set (seeds 1..10, 60 s, 30 conditions) of a candidate:
#   biped robustness --config CANDIDATE.yaml --out results/robustness_CANDIDATE   (the tables: issue 26's closing note)
#
# The map (measured 2026-12-23 on branch search, mujoco as installed; full set = 300 walks):
# - Today's defaults: 176/300. K 0.2 0/10 (falls 2.4-3.1 s), csv 4/10, .mot 1/10, seesaw 0/10, stop 0/10,
#   hardware (alpha 0.8, omega0 5.71, K0/n) 0/10, torso com_x +-1 cm 0/10, com_z +1 cm 0/10, -1 cm 4/10, boom
#   mass_x -25% 4/10, friction 1.2 4/10, contact 6 ms 4/10. With adaptation off the defaults walk at NO fixed omega
#   (4.83, 5, 6, 7, 8, 8.12, 9 rad/s: falls 1.5-3.1 s).
# - The gait of every free-boom walker found leans the torso BACK 0.25-0.38 rad; the falls are the torso falling
#   backward (pitch -0.6 rad, then 'torso too low' / 'pitched over') whenever the gait slows: a stop, the seesaw's
#   tilt (6-7 s, on the plate), alpha 0.8, a com 1 cm back, a low fixed omega.
# - Transplant test (the defaults converged at 20 s, then the model changed, 40 s more): knee kp +10%, friction 1.2
#   and 6 ms contact walk on (their falls are start-up falls: the first step's basin); com_x +-1 cm and com_z +1 cm
#   lose the cycle even from the converged gait (omega drifts to 16 or 6 rad/s, then a fall): structural.
# - Search (about 900 free-boom candidates over these bounds, two runs): the best (configs/robust_free.yaml:
#   foot radius 2.5 cm, hip kp 5, knee kp 13, hip offset -0.1, boom mass_x 1.6) walks 242/300: K 0.2, 0.5, 0.8 all
#   10/10 entrained (0.387 s, 8.12 rad/s within 3%), csv and .mot 10/10, com_z +-1 cm 9-10/10, boom masses 10/10,
#   gains +-10% 8-10/10, friction 9-10/10, contact 7-10/10; stride-to-stride omega noise 0.015 rad/s. It falls on
#   the seesaw 0/10, the stop 0/10, hardware 0/10, com_x +-1 cm 0/10, and its pushes are small: D = 0.75
#   (forward max 3.1 N, min 1.25 N, backward 1.25/0.88 N, no reset at 1.1 0.94 N). No candidate of the search walked
#   the stop, the seesaw, alpha 0.8 or fixed omega 6; com_x +-1 cm walked by fewer than 2%.
# - Robustness and push tolerance trade off along the line from the defaults (D 0.25, 176/300) to that candidate:
#   a quarter of the way D 0.35 and 6/20 of the screen, halfway D 0.57, three quarters D 0.66 (9/20). The key is
#   the knee gain: robust.yaml with knee kp 7 walks 237/300 at D 0.42; knee kp 5 reaches D 0.26 at a 0.427 s step
#   (6/20 of the screen). No point found has D <= 0.25 with the period inside 3% and the robustness above.
# - Locked boom (robot.boom.pitch locked, eq 17, alpha 0; a tether boom that holds the torso upright): the spring
#   variant's gait locked walks 253/300, the locked search's best 271/300 (seesaw, stop, hardware, every margin
#   10/10; noise 0.005 rad/s) but its step period is set by the CPG, not the mechanics: the final period depends on K
#   (0.41 s at K 0.2, 0.39 at 0.5, 0.37 at 0.8), so Fig. 5's K 0.2 and 0.8 miss the 3% band, and .mot walks 4/10.
name: robust_search
description: issue-26 random stage - free boom pitch, alpha = 0, the silent parameters drawn over round-valued bounds, 60 s walks from seed 1
base:
  robot.boom.pitch: free
  cpg.reset_offset_rad: 0.0
  sim.duration_s: 60
  sim.log_every: 20
  seed: 1
stages: [walk]
walk_files: summary
design:
  kind: random
  n: 400
  seed: 26
  bounds:
    robot.foot_radius_m: [0.02, 0.08]
    robot.torso.com_x_m: [-0.01, 0.03]
    robot.torso.com_z_m: [-0.06, 0.02]
    robot.torso.inertia_kgm2: [0.005, 0.03]
    robot.boom.mass_x_kg: [0.5, 3.0]
    robot.boom.mass_z_kg: [0.0, 2.0]
    robot.boom.bearing_damping: [0.0, 0.05]
    pd.kp_hip: [4.0, 15.0]
    pd.kd_hip: [0.05, 0.4]
    pd.kp_knee: [4.0, 20.0]
    pd.kd_knee: [0.01, 0.1]
    cpg.hip_offset_rad: [-0.3, 0.1]
    cpg.coupling_gain: [0.5, 5.0]
    cpg.reference_gain: [3.0, 20.0]
    heel_strike.on_threshold_n: [0.5, 3.0]
    heel_strike.min_air_s: [0.02, 0.08]
    heel_strike.refractory_s: [0.1, 0.2]
    first_step.front_hip_rad: [0.0, 0.4]
    first_step.front_knee_rad: [0.0, 0.3]
    first_step.rear_hip_rad: [-0.3, 0.05]
    first_step.rear_knee_rad: [0.0, 0.3]
    first_step.settle_s: [0.05, 0.3]
    first_step.shift_front_hip_rad: [-0.4, 0.1]
    first_step.shift_rear_hip_rad: [-0.4, 0.1]
    first_step.shift_rear_knee_rad: [0.1, 1.0]
    first_step.shift_s: [0.1, 0.4]
    first_step.swing_s: [0.06, 0.3]
    first_step.swing_knee_rad: [0.2, 1.2]
