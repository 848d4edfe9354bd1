# The terrain study (the paper's Section 6): what the robot walks over, with and without phase resetting.
#   biped study configs/studies/terrain.yaml --out results/reproduce/terrain     (690 walks, ~2 min on 2 cores)
#   biped report --results results/reproduce                                     (adds "Terrain (Section 6)")
# The study folder holds terrain_table.md / .json (what walks, the slope and step limits, the period
# change on each surface) and terrain.png beside the study's own table (bipedcli/terrain_study.py).
# Surfaces on flat ground (the period change on each), the seesaw plate, slopes in 0.5 degree steps
# (a 2 m ramp, then level), steps in 2 mm; each point a whole terrain section, seeds 1..5, 40 s walks
# (omega converged for the period). 'Without phase resetting': resetting and frequency adaptation off.
#
# Measured on the DEFAULT robot (the free boom; issue 26; its walks bit for bit those of main 038ea4e):
#   biped study configs/studies/terrain.yaml --workers 1 --out T
#   grep -v '^| [^|]* | 0/5 |' T/terrain_table.md      (the rows where some seed walked, and the limits)
#   with phase resetting: seeds walking flat ground [1, 2, 3, 4, 5]. Largest slope walked: up 0 deg (tried to 4), down -0.5 deg (tried to -15); largest step walked: up 0 mm (tried to 12), down 0 mm (tried to -40).
#   without phase resetting: seeds walking flat ground []; falling on flat ground too (left out): [1, 2, 3, 4, 5]. no seed walks flat ground under this condition: no limits
#   | terrain | with phase resetting: walked | with phase resetting: step period (s) | with phase resetting: period change | without phase resetting: walked | without phase resetting: step period (s) | without phase resetting: period change |
#   |---|---|---|---|---|---|---|
#   | flat, default | 5/5 | 0.3905 | +0.00 % | 0/5 | - | - |
#   | flat, carpet | 5/5 | 0.4138 | +5.97 % | 0/0 | - | - |
#   | flat, cork | 4/5 | 0.4150 | +6.26 % | 0/0 | - | - |
#   | flat, metal | 3/5 | 0.3012 | -22.86 % | 0/0 | - | - |
#   | seesaw (plate on a pivot) | 0/5 crossed |  |  | - |  |  |
#   | slope -0.5 deg | 5/5 |  |  | - |  |  |
# Every other terrain is 0/5 with phase resetting: the seesaw (not crossed), every upward slope (0.5-4 deg),
# every downward slope steeper than 0.5 deg, every step (up 2-12 mm, down 2-40 mm). Without phase resetting
# (and adaptation) the default robot falls on flat ground from every seed, so that condition has no limits.
# The default robot crosses: flat ground, carpet (5/5), cork (4/5), metal (3/5), a 0.5 deg downward slope.
# The paper's Section 6 procedure where it walks (the spring-boom robot's own walk as the demonstration, the
# hardware numbers; configs/experiment_spring_boom_walk.yaml; the default robot's experiment.yaml falls on flat):
#   biped study configs/studies/terrain.yaml --config experiment_spring_boom_walk.yaml --workers 2 --out T
#   grep -E '^with|^without|^\| (flat|seesaw)' T/terrain_table.md
#   with phase resetting: seeds walking flat ground [1, 2, 3, 4, 5]. Largest slope walked: up 4 deg (tried to 4), down -11.5 deg (tried to -15); largest step walked: up 8 mm (tried to 12), down -40 mm (tried to -40).
#   without phase resetting: seeds walking flat ground [3, 5]; falling on flat ground too (left out): [1, 2, 4]. Largest slope walked: up 2.5 deg (tried to 4), down -3 deg (tried to -15); largest step walked: up 4 mm (tried to 12), down -6 mm (tried to -40).
#   | flat, default | 5/5 | 0.3405 | +0.00 % | 2/5 | 0.5502 | +0.00 % |
#   | flat, carpet | 5/5 | 0.3438 | +0.99 % | 2/2 | 0.5502 | -0.01 % |
#   | flat, cork | 5/5 | 0.3424 | +0.58 % | 2/2 | 0.5502 | -0.01 % |
#   | flat, metal | 5/5 | 0.3390 | -0.43 % | 2/2 | 0.5502 | -0.00 % |
#   | seesaw (plate on a pivot) | 5/5 crossed |  |  | 2/2 crossed |  |  |
# (the table's column order as for the default robot's above). The spring-boom variant itself: --config spring_boom.yaml.
name: terrain
description: surfaces, seesaw, slopes (0.5 deg) and steps (2 mm), with and without phase resetting -> what walks, the slope and step limits, the period change on each surface
base:
  sim.duration_s: 40
  sim.log_every: 20
stages: [walk]
walk_files: summary   # 690 walks: keep their summaries and steps, not recordings and filmstrips
design:
  kind: grid
  keys:
    terrain:
      - {kind: flat, surface: default}
      - {kind: flat, surface: carpet}
      - {kind: flat, surface: cork}
      - {kind: flat, surface: metal}
      - {kind: seesaw}
      - {kind: slope, slope_deg: 0.5}
      - {kind: slope, slope_deg: 1.0}
      - {kind: slope, slope_deg: 1.5}
      - {kind: slope, slope_deg: 2.0}
      - {kind: slope, slope_deg: 2.5}
      - {kind: slope, slope_deg: 3.0}
      - {kind: slope, slope_deg: 3.5}
      - {kind: slope, slope_deg: 4.0}
      - {kind: slope, slope_deg: -0.5}
      - {kind: slope, slope_deg: -1.0}
      - {kind: slope, slope_deg: -1.5}
      - {kind: slope, slope_deg: -2.0}
      - {kind: slope, slope_deg: -2.5}
      - {kind: slope, slope_deg: -3.0}
      - {kind: slope, slope_deg: -3.5}
      - {kind: slope, slope_deg: -4.0}
      - {kind: slope, slope_deg: -4.5}
      - {kind: slope, slope_deg: -5.0}
      - {kind: slope, slope_deg: -5.5}
      - {kind: slope, slope_deg: -6.0}
      - {kind: slope, slope_deg: -6.5}
      - {kind: slope, slope_deg: -7.0}
      - {kind: slope, slope_deg: -7.5}
      - {kind: slope, slope_deg: -8.0}
      - {kind: slope, slope_deg: -8.5}
      - {kind: slope, slope_deg: -9.0}
      - {kind: slope, slope_deg: -9.5}
      - {kind: slope, slope_deg: -10.0}
      - {kind: slope, slope_deg: -10.5}
      - {kind: slope, slope_deg: -11.0}
      - {kind: slope, slope_deg: -11.5}
      - {kind: slope, slope_deg: -12.0}
      - {kind: slope, slope_deg: -12.5}
      - {kind: slope, slope_deg: -13.0}
      - {kind: slope, slope_deg: -13.5}
      - {kind: slope, slope_deg: -14.0}
      - {kind: slope, slope_deg: -14.5}
      - {kind: slope, slope_deg: -15.0}
      - {kind: step, step_height_m: 0.002}
      - {kind: step, step_height_m: 0.004}
      - {kind: step, step_height_m: 0.006}
      - {kind: step, step_height_m: 0.008}
      - {kind: step, step_height_m: 0.01}
      - {kind: step, step_height_m: 0.012}
      - {kind: step, step_height_m: -0.002}
      - {kind: step, step_height_m: -0.004}
      - {kind: step, step_height_m: -0.006}
      - {kind: step, step_height_m: -0.008}
      - {kind: step, step_height_m: -0.01}
      - {kind: step, step_height_m: -0.012}
      - {kind: step, step_height_m: -0.014}
      - {kind: step, step_height_m: -0.016}
      - {kind: step, step_height_m: -0.018}
      - {kind: step, step_height_m: -0.02}
      - {kind: step, step_height_m: -0.022}
      - {kind: step, step_height_m: -0.024}
      - {kind: step, step_height_m: -0.026}
      - {kind: step, step_height_m: -0.028}
      - {kind: step, step_height_m: -0.03}
      - {kind: step, step_height_m: -0.032}
      - {kind: step, step_height_m: -0.034}
      - {kind: step, step_height_m: -0.036}
      - {kind: step, step_height_m: -0.038}
      - {kind: step, step_height_m: -0.04}
    cpg:
      - {}                                        # phase resetting and adaptation (the defaults)
      - {phase_reset: false, adaptation: false}   # without
seeds: 5
