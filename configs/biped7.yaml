# The bundled 7-link biped with ankles (issue 19; models/biped7.xml: its size, masses, feet and ranges are
# documented there as assumptions). Not the paper's robot: the paper's method (the same demonstration's
# hip, knee and ankle DMPs, eq 10-11 coupling, eq 17 phase resetting, eq 18 frequency adaptation) on a
# robot with feet. Every value below is ours, found by a search like the 5-link's (configs/studies/
# free_pitch.yaml; 2026-12-17: about 1,600 random and mutated walks of 20 s from seed 0, then about 800
# mutations scored on seeds 1-4 over 15 s, then the best six on seeds 1-10 over 60 s: this one walks all
# ten, step period 0.30 s, about 0.5 m/s; the values are the search's to the last digit: rounded to 6
# significant digits, seed 8 falls in the first step at 2.9 s, the start is that sensitive). The keys not
# listed are the defaults (configs/default.yaml):
# the free boom pitch, eq 17 without offset, r0, the heel-strike detector.
#   biped walk --config biped7.yaml --duration 60 --set seed=N
# Two keys were set afterwards from the stride map's Floquet multipliers (biped analyze floquet; the study
# configs/studies/biped7_stability.yaml reruns it), both ours (the paper has neither this robot nor
# either value):
# - robot.contact_dmin 0.01: with MuJoCo's default impedance (0.9 at zero penetration) the trailing toe
#   chattered at push-off, 3-4 contacts made and broken at almost no force, their number changing with
#   a perturbation of 1e-7: the stride map had jumps at every scale, no fixed point converged and no
#   multipliers could be claimed. A contact soft at first touch (0.01, rising to 0.95 over 1 mm: a foot
#   pad's compliance) lifts and lands each sole point once per step; the walk and its start are the same
#   (seeds 1-10 walk 60 s, step period 0.30 s).
# - cpg.reference_gain 5 (the 5-link's 11.43): with it the 7-link's period-one gait is a saddle, max
#   |lambda| 1.21 (the limbs' common phase lag behind phi_ref: the heel strike that the lag moves resets
#   phi_ref, which moves the lag further), and the walk wanders around it without settling (the map
#   iterated from the warm-up moves 0.02-0.09 per stride after 80 strides); 8: 1.09; 5: 0.786, the walk's
#   own decay after a push 0.787 (the Jacobian predicts 0.791); 25 falls in 3 s.
robot:
  foot_radius_m: null  # the former default, pinned (issue 26)
  model: biped7.xml          # the bundled model, found by name from any folder
  contact_dmin: 0.01         # soft at first touch, so that no toe chatters (see above)
  boom:
    bearing_damping: 0.00819891  # the former default, pinned (issue 26)
    mass_x_kg: 2.069998857894021          # the boom's effective masses (searched, as the 5-link's)
    mass_z_kg: 0.5063545509737598
    bearing_friction_nm: 0.0215245        # the 5-link's defaults when this was searched (kept: same 7-link)
  torso:
    inertia_kgm2: 0.0184132  # the former default, pinned (issue 26)
    com_x_m: 0.0009869687164734842     # the torso's centre of mass: at the hip axis, slightly below it (searched)
    com_z_m: -0.04216258334833694
pd:                          # low-gain PD (searched): stiffer hips and knees than the 5-link's, a soft ankle
  kp_hip: 13.514731722405628
  kd_hip: 0.22198488074249673
  kp_knee: 22.599685170531465
  kd_knee: 0.19583144666329116
  kp_ankle: 0.772553075679431         # a compliant ankle: the sole settles flat, the DMP only biases it
  kd_ankle: 0.0956860136916156
cpg:
  coupling_gain: 1.54163     # the 5-link's default when this was searched (kept: same 7-link)
  reference_gain: 5.0        # stable period-one gait (see above; the 5-link's 11.43 is a saddle here)
  hip_offset_rad: -0.25307199169713335
  ankle_offset_rad: 0.1697547460616211 # dorsiflexed against the demonstration's mean (-0.075 rad): searched
first_step:                  # the ankles: each sole flat (front/rear_ankle_rad null)
  front_hip_rad: 0.35
  front_knee_rad: 0.26907750793947904
  rear_hip_rad: 0.0056207678147293105
  rear_knee_rad: 0.09458561586043322
  shift_front_hip_rad: -0.1608034318436301
  shift_rear_hip_rad: -0.10396257089424565
  shift_rear_knee_rad: 0.6511468490237508
  shift_s: 0.1856320911070341
  swing_s: 0.19037209230768729
  swing_knee_rad: 0.410420175545373
  settle_s: 0.124893         # the 5-link's default when this was searched (kept: same 7-link)
heel_strike:
  refractory_s: 0.15205  # the former default, pinned (issue 26)
  on_threshold_n: 1.81823  # the former default, pinned (issue 26)
  min_air_s: 0.0478836  # the former default, pinned (issue 26)
