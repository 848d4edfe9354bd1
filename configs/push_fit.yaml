# Issue 26: the former defaults (issue 17's search, free boom pitch, eq 17 with alpha = 0), kept as a named
# parameter set: fitted to the paper's push numbers at one operating point (D = 0.251 over the seven numbers,
# forward with resetting max/min 2.63, with/without at 1.1 2.2, backward better with resetting at all 63 phases),
# but narrow: 52 % of the robustness set (K = 0.2 falls at 2.4-3.1 s, the OpenSim recordings 4/10 and 1/10, the
# torso's centre of mass moved 1 cm falls, see README "How robust is the gait"). No part the paper does not have:
# the same robot as the defaults with other values of the silent parameters (its point foot is the model's 2 cm sphere).
#   biped reproduce --config push_fit.yaml --out results/push_fit
#   biped robustness --config push_fit.yaml --normative none --out results/robustness_push_fit
robot:
  foot_radius_m: null
  boom:
    mass_x_kg: 1.33064
    mass_z_kg: 0.863873
    bearing_damping: 0.00819891
  torso:
    com_x_m: 0.0115612
    com_z_m: -0.00604773
    inertia_kgm2: 0.0184132
pd:
  kp_hip: 7.5
  kd_hip: 0.0929695
  kp_knee: 7.14095
  kd_knee: 0.0232415
cpg:
  hip_offset_rad: -0.2
  coupling_gain: 2.5
  reference_gain: 11.4346
heel_strike:
  on_threshold_n: 1.81823
  min_air_s: 0.0478836
  refractory_s: 0.15205
first_step:
  front_hip_rad: 0.347651
  front_knee_rad: 0.0930189
  rear_hip_rad: -0.011367
  rear_knee_rad: 0.0190723
  settle_s: 0.122431
  shift_front_hip_rad: -0.296497
  shift_rear_hip_rad: -0.142444
  shift_rear_knee_rad: 0.260126
  shift_s: 0.163803
  swing_s: 0.105053
  swing_knee_rad: 0.655572
