# The robustness set of `biped robustness` (issue 26): the conditions a config is walked over, each
# from seeds 1..N, and what counts as passing. Copy this file, edit it and pass it with --set-file.
#
# A condition is a name and a list of overrides (dotted config keys). A value is either absolute
# (`robot.foot_friction: 0.8`) or RELATIVE to the config under test:
#   {add: 0.01}                      the config's value + 0.01
#   {times: 1.25}                    the config's value x 1.25
#   {times: 0.5, of: sim.duration_s} x 0.5 of another key's value
# `overrides_from: FILE` takes every key of a config file (a bundled one by its name) as overrides.
# `recordings: true` stands for one condition per walking recording at hand (the bundled demo, every
# recording found in ../shared/data or --recordings DIR; each learned once), its name the file's.
# `passes` says what counts: walk (60 s without a fall; the default), crossed (walked and both feet
# beyond the terrain's feature: the seesaw), stopped (at rest standing at the end: sim.stop_at_s).
# `check` adds numbers the walk must end at: step_period_s and/or omega_rad_s within `tolerance`
# (a fraction; the values below are the paper's Fig. 5, bipedcli/settings/paper.py).
name: robustness
description: the paper's claims and small changes of the model, each from seeds 1..10 for 60 s
seeds: 10
duration_s: 60
quick: {seeds: 2, duration_s: 25}
conditions:
  - name: as configured
    description: the config under test, unchanged (the seeds are the test)
  - name: K 0.2
    description: "Fig. 5: adaptation gain 0.2 from omega0 = 4.83 rad/s"
    overrides: {cpg.adaptation_gain: 0.2, cpg.omega0_rad_s: 4.83}
    check: {step_period_s: 0.387, omega_rad_s: 8.12, tolerance: 0.03}
  - name: K 0.5
    description: "Fig. 5: adaptation gain 0.5 from omega0 = 4.83 rad/s"
    overrides: {cpg.adaptation_gain: 0.5, cpg.omega0_rad_s: 4.83}
    check: {step_period_s: 0.387, omega_rad_s: 8.12, tolerance: 0.03}
  - name: K 0.8
    description: "Fig. 5: adaptation gain 0.8 from omega0 = 4.83 rad/s"
    overrides: {cpg.adaptation_gain: 0.8, cpg.omega0_rad_s: 4.83}
    check: {step_period_s: 0.387, omega_rad_s: 8.12, tolerance: 0.03}
  - name: recordings
    description: weights learned from each recording at hand
    recordings: true
  - name: seesaw
    description: "Sec. 6: over the seesaw-like plate (terrain.kind seesaw)"
    overrides: {terrain.kind: seesaw}
    passes: crossed
  - name: stop
    description: "Sec. 6: a stop at 20 s, at rest standing at the end"
    overrides: {sim.stop_at_s: 20}
    passes: stopped
  - name: hardware settings
    description: "Sec. 6's settings on the config under test: omega0 5.71 rad/s, K = K0/n with K0 0.05, alpha 0.8"
    overrides: {cpg.omega0_rad_s: 5.71, cpg.anneal: true, cpg.anneal_k0: 0.05, cpg.reset_offset_rad: 0.8}
  - name: experiment.yaml
    description: "every override of the bundled Section 6 config (configs/experiment.yaml: the paper's procedure, the demonstration a walk of the default robot, its hardware numbers)"
    overrides_from: experiment.yaml
  - name: torso com x +1 cm
    overrides: {robot.torso.com_x_m: {add: 0.01}}
  - name: torso com x -1 cm
    overrides: {robot.torso.com_x_m: {add: -0.01}}
  - name: torso com z +1 cm
    overrides: {robot.torso.com_z_m: {add: 0.01}}
  - name: torso com z -1 cm
    overrides: {robot.torso.com_z_m: {add: -0.01}}
  - name: boom masses x0.75
    overrides: {robot.boom.mass_x_kg: {times: 0.75}, robot.boom.mass_z_kg: {times: 0.75}}
  - name: boom masses x1.25
    overrides: {robot.boom.mass_x_kg: {times: 1.25}, robot.boom.mass_z_kg: {times: 1.25}}
  - name: hip gains x0.9
    description: the hip servo's kp and kd, both
    overrides: {pd.kp_hip: {times: 0.9}, pd.kd_hip: {times: 0.9}}
  - name: hip gains x1.1
    description: the hip servo's kp and kd, both
    overrides: {pd.kp_hip: {times: 1.1}, pd.kd_hip: {times: 1.1}}
  - name: knee gains x0.9
    description: the knee servo's kp and kd, both
    overrides: {pd.kp_knee: {times: 0.9}, pd.kd_knee: {times: 0.9}}
  - name: knee gains x1.1
    description: the knee servo's kp and kd, both
    overrides: {pd.kp_knee: {times: 1.1}, pd.kd_knee: {times: 1.1}}
  - name: foot friction 0.8
    overrides: {robot.foot_friction: 0.8}
  - name: foot friction 1.2
    overrides: {robot.foot_friction: 1.2}
  - name: contact 3 ms
    overrides: {robot.contact_timeconst_s: 0.003}
  - name: contact 6 ms
    overrides: {robot.contact_timeconst_s: 0.006}
