# The paper's Section 6 procedure on the default robot (the free boom, eq 17's reset as configured):
# the human trajectory "did not work on the hardware", so the paper learned the DMPs from "a trajectory
# recorded from a state-machine controller's successful walking" and walked with omega0 = 5.71 rad/s
# (period 1.1 s), the annealed adaptation gain K = K0 / n with K0 = 0.05 and the reset offset alpha = 0.8 rad.
# Here the recording is our default robot's own successful walk (demos/robot_walk/: leg R's measured hip
# and knee angles from 30 s on, phase 0 at the walk's measured heel strikes; its header says the commands
# that regenerate it). Our assumption where the paper is silent: amplitude r0 = 1 (the recording is already
# the robot's size; the paper's r0 = 0.7 scales the human recording of Section 5).
#   biped reproduce --config configs/experiment.yaml --out results/experiment
# (a bundled config is found by its name too: --config experiment.yaml). The former Section 6 config
# (the human recording on the spring-boom variant, where these settings walk) is experiment_spring_boom.yaml.
demo:
  path: robot_walk
cpg:
  omega0_rad_s: 5.71
  anneal: true
  anneal_k0: 0.05
  reset_offset_rad: 0.8
  amplitude_r0: 1.0
