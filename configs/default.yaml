# bipedcli defaults: the paper's values where it gives one (see each field's description
# in bipedcli/config.py for the choices we made where it is silent).
seed: 0
demo:
  path: null
  format: auto
  csv:
    time_column: time_s
    hip_column: hip_flexion_deg
    knee_column: knee_flexion_deg
    hip_sign: 1
    knee_sign: 1
    units: deg
  mot:
    time_column: time
    hip_column: hip_flexion_r
    knee_column: knee_angle_r
    hip_sign: 1
    knee_sign: -1
    units: deg
  markers:
    time_column: TimeStamp
    x_suffix: .PosX
    y_suffix: .PosY
    trunk: RSHO
    hip: RGTRO
    knee: RLEK
    ankle: RLM
    heel: RHEE
    vertical_force: FP2.ForY
    force_threshold: 0.1
  resample_hz: null
  max_gap_s: 0.1
  lowpass_hz: 6.0
  min_cycles: 2.0
  heel_strike: auto
period:
  min_period_s: 0.4
  max_period_s: 3.0
  zero_pad: 64
  n_harmonics: 6
  report: harmonic_fit
dmp:
  n_kernels: 30
  alpha_z: 25.0
  beta_z: 6.25
  mu: 1.0
  overlap: 0.5
  cycle_harmonics: 10
lwr:
  method: batch
  forgetting: 1.0
  epochs: 20
  p0: 1000000.0
  samples: 400
