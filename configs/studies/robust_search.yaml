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
# The map (measured 2026-12-23 on branch search, mujoco as installed; full set = 300 walks). Since issue 26 the
# search's best (robust_free.yaml below) is the defaults, and 'the defaults' below are the former ones (push_fit.yaml):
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
#
# Round 2 (measured 2026-12-23 on branch robust2; scripts outside the package; one process; full set = 250 walks of
# `biped robustness --normative none --workers 1 --config X`; D coarse = `biped perturb sweep --set
# sweep.phase_step_rad=0.5`, which reads 0.258 on the defaults against 0.25 at 0.1 rad):
# WHY the free boom falls (one walk's time series each, robust_free.yaml):
# - The stop: at the heel strike after sim.stop_at_s the amplitude r decays (1/(mu omega) = 0.12 s) to the standing
#   posture (hips y_m +-0.25 about the torso, knees y_m). That posture puts both feet level only at the gait's lean
#   (pitch -0.29 rad); the robot rests on the front foot alone (the rear foot never touches again), vaults FORWARD
#   over it with the walking speed (0.3 m/s; the boom's x mass adds kinetic energy, not weight) and falls with the
#   torso pitched forward (+0.7 rad) about 1 s after the stop: not the gait's backward fall. Patched stops (outside
#   the package) all fall 1.2-1.9 s after a stop at 10 s: a hip split of 0.35, 0.45, 0.55 rad (seeds 1-3); a slow
#   amplitude decay of 0.5 and 1 s with eq 17 still resetting (seed 1: the swing clearance vanishes while the body
#   still moves, the feet scuff, it trips forward); the swinging leg ending in front (seeds 1-2). Our reading: a free
#   torso comes to rest only with a posture placed in the world frame (a balance controller), a part the paper does
#   not have (its future work: walking termination); the stop logic is not a bug and was left as it is.
#   LATER (issue 26, the stop's own design): the swinging leg ending in front WITH a knee split (front knee 0.16
#   straighter, rear 0.16 more flexed) and, from that last step's strike, the hips narrowed to +-0.25 rad does come
#   to rest (sim.stop_posture: last_step, now the default: seeds 1..10 at 15, 20, 25, 33.3 s, 40 of 40); the map
#   above is of the former stop (sim.stop_posture: strike_ahead).
# - The seesaw: our plate is the paper's (centre 7 mm high, 2 mm thick; 0.6 m long: 1.3 deg), not harsher. At
#   terrain.feature_x_m 1 m the gait has not yet converged (omega 6.1 of 8.1 rad/s on the plate), but converged (4 m,
#   omega 7.93) it falls too, and with a 1.2 m plate (0.67 deg) and with K 0.2: on the plate's rising half the steps
#   lengthen (0.44-0.54 s), the robot stalls, walks backward and the torso falls back. The same on plain ground:
#   robust_free and the defaults fall on a 0.5 deg uphill slope (terrain.kind slope at 4 m, seed 0); the defaults
#   walk 0.5 deg downhill, robust_free 1 deg downhill (speeding up to omega 10.4); the locked boom walks +-0.5 deg.
# - com_x +-1 cm, moved on the converged gait (robust_free, seed 1, at 20 s; body_ipos changed in place): +1 cm
#   shortens the steps (0.39 -> 0.37 -> 0.25 -> 0.20 s), eq 19 follows (omega 8.0 -> 8.3 -> 11.0 -> 14.4 rad/s), the
#   torso pitches forward (+0.9 rad) and falls 1.2 s later; -1 cm lengthens them (0.41, 0.53 s; omega 7.8 -> 6.3),
#   the torso leans back to -0.52 rad and falls 2.1 s later. The torso's pitch and the step period run away together
#   within 2-3 steps, the adaptation following: the free torso (com 5 mm below the hip) has almost no passive restoring
#   torque, and its lean sets the step. Our reading: what slows the step (uphill, the plate, a com behind) makes the
#   torso lean back further and slows it more; the same runaway, which the locked boom cuts by holding the pitch.
# - Hip offset -0.2 .. 0.1 with com_x 0.014 on robust_free: every one falls on the 0.5 deg slope (17.5-18.2 s) and
#   on the converged seesaw (15.7-16.7 s); com_x 0.005 or 0.025 falls on flat ground (2.0-2.8 s).
# What was searched (screen of 20: default 40 s and K 0.2 60 s / K 0.8 30 s entrained, csv, .mot, stop at 10 s,
# seesaw, hardware, com x/z +-1 cm, boom x0.75, hip gains x0.9, knee gains x1.1, friction 0.8/1.2, contact 3/6 ms,
# seed 6):
# - From robust_free with the new levers (half of the mutations on them): com_z down to -0.10 (the schema's bound),
#   inertia to 0.05, foot radius to 0.10, first_step.mode trajectory (step_s, lean_gain), first_step.torso_pitch_rad,
#   heel-strike thresholds, hip/knee damping, coupling/reference gain, hip offset: 56 candidates, best 15/20
#   (robust_free 14/20); its full set 75 % (robust_free re-measured 77 %): the same five walls, no gain.
# - A low torso com (com_z -0.03 .. -0.10, 287 candidates): with hip offset 0 .. 0.1 such gaits walk 40 s but entrain
#   to a fast cycle (0.26-0.29 s, omega 10.8-12.2 rad/s: outside 3 %); torso inertia 0.04 brings 0.405 s but falls at
#   2.6 s; the best entrained point (com_z -0.03, hip offset 0.1, hip kp 6, knee kp 12) 13/20 with the same walls.
#   Without the period gate, three such fast walkers (com_z -0.03/-0.05/-0.08; 0.26-0.28 s) walk 9-11/20 and still
#   fall on the stop, the seesaw, the hardware settings and com_x +1 cm: a pendulum torso is not the cure either.
# - first_step.mode trajectory on robust_free and on the defaults: falls backward at 1.1 s (pitch -1.2) before the CPG.
# - Round foot on the defaults: radius 0.025 11/20 (D coarse 0.273), 0.03 9/20 (0.268), 0.04 7/20 (0.316).
# - The defaults rounded to two significant digits: 10/20 but a different set (csv and .mot fall), D coarse 0.273.
# - The first step alone on the defaults (125 candidates; the pushes fork from the same converged gait, so D stays):
#   best 12/20 on the screen's seeds, 48 % of the full set (defaults 52 %): it fits the screen's seeds, not the basin.
# - More bearing damping on the boom's pitch (0.05, 0.1 = the schema's bound; robust_free has 0.01): 11/20 and 7/20
#   without the period gate, com_x +-1 cm, stop, seesaw and hardware still fall.
# - The hip gain trades too: robust_free with hip kp 6 13/20 of the screen, full set 58 % (as configured 8/10,
#   K 0.2 5/10), D 0.58 at 0.1 rad (forward with resetting 1.6-3.9 N); hip kp 7.5 8/20.
# Result: no free-boom point better than robust_free.yaml (77 %, D 0.75); no point with D <= 0.25 above the
# defaults (52 %, D 0.25). Of round 2's 92 candidates that walked the entrained default walk, none passed the stop,
# the seesaw, the hardware settings or com_x +-1 cm (seed 1-2 of the screen); round 1: none of about 900 the first
# three, fewer than 2 % com_x. The free boom is not made robust to the whole set by the silent parameters.
# measured around the former defaults (before issue 26 chose the robustness search's point): kept on them
config: ../push_fit.yaml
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
