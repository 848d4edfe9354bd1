<!--
  Planar 5-link biped of Nakanishi et al. (2004), Section 2 (the robot of Endo et al.).
  Torso 1.0 kg, thighs 0.43 kg, shanks 0.05 kg, leg links 0.2 m, rounded soles, no ankles.
  Hips: direct drive. Knees: 2:1 transmission (gear 2: a +-1.5 Nm motor gives +-3 Nm).
  Knee flexion is limited to [0, 2.5] rad: the knee cannot hyperextend.
  The tether boom is three joints on the torso: slide x, slide z and pitch (rooty). What the boom
  does to them is config (robot.boom, applied by bipedcli.robot.model with MjSpec): pitch free (the
  paper's "constrained within the sagittal plane by a tether boom": only a small bearing friction),
  spring (a pitch spring-damper to the world, a named variant) or locked; the boom's effective
  masses are armature on the slides. The torso's centre of mass and pitch inertia are config too
  (robot.torso; the inertial below is overridden, its mass 1.0 kg is the paper's).
  Angles: hip and knee flexion positive; torso pitch positive = leaning forward.
  Only the feet collide, with the floor. 1 ms step, implicitfast.
-->
<mujoco model="biped5">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast" gravity="0 0 -9.81"/>
  <visual>
    <global offwidth="960" offheight="540"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.6 0.6 0.6" specular="0.1 0.1 0.1"/>
  </visual>
  <default>
    <joint damping="0.01" armature="0.0005"/>
    <geom contype="0" conaffinity="0" rgba="0.3 0.45 0.75 1"/>
    <default class="foot">
      <geom type="sphere" size="0.02" contype="1" conaffinity="1" friction="1.0 0.005 0.0001"
            solref="0.004 1" solimp="0.9 0.95 0.001" rgba="0.15 0.15 0.15 1"/>
    </default>
  </default>

  <!-- bipedcli's robot description (bipedcli/robot/description.py): each leg's joints by kind, from the
       torso down (each actuator has its joint's name), and its foot (touch sensor, site and geom);
       the boom's joints and the torso body. -->
  <custom>
    <text name="bipedcli.legs" data="L: hip=hip_l knee=knee_l foot=foot_l; R: hip=hip_r knee=knee_r foot=foot_r"/>
    <text name="bipedcli.root" data="x=rootx z=rootz pitch=rooty torso=torso"/>
  </custom>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.93 0.95 1.0" rgb2="0.75 0.8 0.9" width="64" height="64"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.85 0.85 0.85" rgb2="0.7 0.7 0.7" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="20 20" reflectance="0.05"/>
  </asset>

  <worldbody>
    <light pos="0 -2 3" dir="0 1 -1" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" type="plane" size="50 1 0.1" material="grid" contype="1" conaffinity="1" friction="1.0 0.005 0.0001"/>
    <body name="torso" pos="0 0 0.4">
      <joint name="rootx" type="slide" axis="1 0 0" damping="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" damping="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" damping="0"/>
      <inertial pos="0 0 0.05" mass="1.0" diaginertia="0.004 0.004 0.002"/>
      <geom name="torso" type="capsule" fromto="0 0 0 0 0 0.1" size="0.03" rgba="0.75 0.4 0.25 1"/>
      <camera name="side" pos="0 -1.3 0.0" xyaxes="1 0 0 0 0 1" mode="trackcom"/>
      <body name="thigh_l" pos="0 0.04 0">
        <joint name="hip_l" type="hinge" axis="0 -1 0" range="-1.5 1.5"/>
        <inertial pos="0 0 -0.1" mass="0.43" diaginertia="0.0015 0.0015 0.0001"/>
        <geom name="thigh_l" type="capsule" fromto="0 0 0 0 0 -0.2" size="0.015" rgba="0.2 0.5 0.85 1"/>
        <body name="shank_l" pos="0 0 -0.2">
          <joint name="knee_l" type="hinge" axis="0 1 0" range="0 2.5"/>
          <inertial pos="0 0 -0.1" mass="0.05" diaginertia="0.0002 0.0002 0.00001"/>
          <geom name="shank_l" type="capsule" fromto="0 0 0 0 0 -0.18" size="0.01" rgba="0.2 0.5 0.85 1"/>
          <geom name="foot_l" class="foot" pos="0 0 -0.18"/>
          <site name="foot_l" pos="0 0 -0.18" size="0.022"/>
        </body>
      </body>
      <body name="thigh_r" pos="0 -0.04 0">
        <joint name="hip_r" type="hinge" axis="0 -1 0" range="-1.5 1.5"/>
        <inertial pos="0 0 -0.1" mass="0.43" diaginertia="0.0015 0.0015 0.0001"/>
        <geom name="thigh_r" type="capsule" fromto="0 0 0 0 0 -0.2" size="0.015" rgba="0.85 0.35 0.35 1"/>
        <body name="shank_r" pos="0 0 -0.2">
          <joint name="knee_r" type="hinge" axis="0 1 0" range="0 2.5"/>
          <inertial pos="0 0 -0.1" mass="0.05" diaginertia="0.0002 0.0002 0.00001"/>
          <geom name="shank_r" type="capsule" fromto="0 0 0 0 0 -0.18" size="0.01" rgba="0.85 0.35 0.35 1"/>
          <geom name="foot_r" class="foot" pos="0 0 -0.18"/>
          <site name="foot_r" pos="0 0 -0.18" size="0.022"/>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Each joint's low-gain PD servo as a MuJoCo actuator: force = (kp y + kd dy/dt) / g - kp/g^2 length
       - kd/g^2 velocity, with length = g q: at the joint, tau = g force = kp (y - q) + kd (dy/dt - dq/dt),
       clipped by forcerange to the motor limit (+-1.5 Nm; +-3 Nm at the 2:1 knee). The controller sets
       ctrl = (kp y + kd dy/dt) / g; gains and limits come from the config (pd.*, robot.*). -->
  <actuator>
    <general name="hip_l" joint="hip_l" gear="1" gaintype="fixed" gainprm="1" biastype="affine" biasprm="0 -11.5 -0.27" forcerange="-1.5 1.5" ctrllimited="false"/>
    <general name="knee_l" joint="knee_l" gear="2" gaintype="fixed" gainprm="1" biastype="affine" biasprm="0 -4.6 -0.0235" forcerange="-1.5 1.5" ctrllimited="false"/>
    <general name="hip_r" joint="hip_r" gear="1" gaintype="fixed" gainprm="1" biastype="affine" biasprm="0 -11.5 -0.27" forcerange="-1.5 1.5" ctrllimited="false"/>
    <general name="knee_r" joint="knee_r" gear="2" gaintype="fixed" gainprm="1" biastype="affine" biasprm="0 -4.6 -0.0235" forcerange="-1.5 1.5" ctrllimited="false"/>
  </actuator>

  <sensor>
    <touch name="foot_l" site="foot_l"/>
    <touch name="foot_r" site="foot_r"/>
  </sensor>
</mujoco>
