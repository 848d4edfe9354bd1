# Issue 19: the 7-link's Floquet multipliers against its two contact and coupling choices of
# configs/biped7.yaml (robot.contact_dmin, cpg.reference_gain). Run with the 7-link's config:
#   biped study configs/studies/biped7_stability.yaml --config biped7.yaml --out results/biped7_stability
# Measured 2026-12-17 with this file (8 points, 2 workers, 21 minutes on a shared 2-core machine; max |lambda|
# with / without phase resetting, eps 1e-6 checked at eps2 1e-5):
#   contact_dmin 0.01 (biped7.yaml): reference_gain 3: 0.801 / 0.795;  5 (biped7.yaml): 0.786 / 0.794;
#     8: 1.088 / none (self-check 0.52);  11.43 (the 5-link's): 1.208 / 0.798. Step period 0.303-0.308 s.
#   contact_dmin 0.9 (MuJoCo's default): no multipliers at any reference_gain: the self-checks fail (relative
#     errors 0.9-1.7 where printed; at 5 and 11.43 neither condition passes, the study prints why) or eps and
#     eps2 disagree (1.28 against 0.74 at 3; 1.24 against 0.92 at 8, no reset), which
#     analyze.eps_max_rel_diff now refuses; every point walks (step period 0.305-0.307 s).
#   reference_gain 25 (not in the grid) falls in the sweep's warm-up at 3.2 s.
name: biped7_stability
description: "the 7-link's max |lambda| against the reference coupling and the contact's impedance at first touch"
stages: [walk, floquet]
design:
  kind: grid
  keys:
    robot.contact_dmin: [0.01, 0.9]
    cpg.reference_gain: [3.0, 5.0, 8.0, 11.4346]
