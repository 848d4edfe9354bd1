# Issue 19: the 7-link's Floquet multipliers against its two contact and coupling choices of
# configs/biped7.yaml (robot.contact_dmin, cpg.reference_gain). Run with the 7-link's config:
#   biped study configs/studies/biped7_stability.yaml --config biped7.yaml --out results/biped7_stability
# Measured 2026-12-17 (biped analyze floquet, eps 1e-6, one point at a time):
#   contact_dmin 0.9 (MuJoCo's default), reference_gain 11.43: no fixed point (Newton's residual 0.02;
#     the trailing toe chatters, the map is not smooth); self-check error 1.05: no multipliers
#   contact_dmin 0.01, reference_gain 11.43: max |lambda| 1.208 (a saddle), the walk never settles
#   contact_dmin 0.01, reference_gain 8:     max |lambda| 1.088
#   contact_dmin 0.01, reference_gain 5:     max |lambda| 0.786 (the defaults of biped7.yaml)
#   contact_dmin 0.01, reference_gain 25:    falls in the sweep's warm-up (3.2 s)
name: biped7_stability
description: "the 7-link's max |lambda| against the reference coupling and the contact's impedance at first touch"
stages: [walk, floquet]
design:
  kind: grid
  keys:
    robot.contact_dmin: [0.01, 0.9]
    cpg.reference_gain: [3.0, 5.0, 8.0, 11.4346]
