# The paper's hardware settings (Section 6): omega0 = 5.71 rad/s (period 1.1 s), the annealed
# adaptation gain K = K0 / n with K0 = 0.05, and the phase-reset offset alpha = 0.8 rad.
# Everything else is the defaults (bipedcli/config.py). Use:
#   biped reproduce --config configs/experiment.yaml --out results/experiment
# (a bundled config is found by its name too: --config experiment.yaml)
cpg:
  omega0_rad_s: 5.71
  anneal: true
  anneal_k0: 0.05
  reset_offset_rad: 0.8
