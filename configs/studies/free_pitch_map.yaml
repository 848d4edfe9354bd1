# Issue 17: the map around the defaults (free boom pitch, eq 17 without offset), one key at a time:
# which values of the silent parameters still walk 60 s from seeds 1-3, with what period and omega.
#   biped study configs/studies/free_pitch_map.yaml --workers 1 --out results/free_pitch_map
# (about 6 minutes on one core). The search that found the defaults is configs/studies/free_pitch.yaml
# (its random stage; research/ on the robot-research branch holds the evolutionary stages).
# measured around the former defaults (before issue 26 chose the robustness search's point): kept on them
config: ../push_fit.yaml
name: free_pitch_map
description: one key at a time around the free-pitch defaults (alpha = 0) - walks 60 s from seeds 1-3?
base:
  sim.duration_s: 60
  sim.log_every: 20
stages: [walk]
walk_files: summary
seeds: [1, 2, 3]
design:
  kind: one_at_a_time
  keys:
    robot.boom.pitch: [spring, locked]                 # default free
    robot.boom.mass_x_kg: [0.0, 0.5, 1.0, 1.6, 2.0]     # default 1.33 kg
    robot.boom.mass_z_kg: [0.0, 0.5, 1.3, 2.0]          # default 0.86 kg
    robot.boom.bearing_friction_nm: [0.0, 0.01, 0.04]   # default 0 Nm
    robot.torso.com_z_m: [-0.04, -0.02, 0.0, 0.02, 0.05]  # default -0.006 m (at the hip axis)
    robot.torso.com_x_m: [0.0, 0.005, 0.02]             # default 0.012 m
    robot.torso.inertia_kgm2: [0.004, 0.01, 0.03]       # default 0.018 kg m^2
    pd.kp_hip: [6.0, 10.0]                              # default 7.5 Nm/rad
    pd.kd_hip: [0.05, 0.15]                             # default 0.093 Nms/rad
    pd.kp_knee: [5.0, 10.0]                             # default 7.1 Nm/rad
    pd.kd_knee: [0.01, 0.05]                            # default 0.023 Nms/rad
    cpg.hip_offset_rad: [-0.3, -0.1, 0.0, 0.186]        # default -0.2 rad
    cpg.coupling_gain: [0.8, 3.0]                       # default 2.5
    cpg.reference_gain: [5.0, 20.0]                     # default 11.4
    cpg.reset_offset_rad: [0.1, 0.25]                   # default 0 (eq 17)
