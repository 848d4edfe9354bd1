<!--
  Planar 7-link biped with ankles (issue 19: bring your own robot): torso, 2 thighs, 2 shanks, 2 feet.
  Not the paper's robot (its 5-link biped has no ankles): a sibling of models/biped5.xml of about its
  size and mass, with an actuated ankle and a flat foot per leg. Every number below that the paper
  does not give is our assumption:

  * size: hip axis 0.40 m above the sole, as the 5-link's (paper: 0.4 m tall); thigh 0.20 m (paper);
    shank 0.175 m from the knee to the ankle and the ankle 0.025 m above the sole, so that knee to
    sole is the paper's 0.20 m shank (the 5-link's 0.18 m shank capsule + its 0.02 m sole sphere);
  * mass: torso 1.0 kg, thighs 0.43 kg, shanks 0.05 kg (the paper's); feet 0.05 kg each (ours: a
    light aluminium sole and the ankle's horn, so the leg's mass stays near the hip like the paper's);
    link inertias are slender-rod estimates (ours); the torso's centre of mass and inertia are config
    (robot.torso, applied by bipedcli.robot.model), as for the 5-link;
  * foot: a flat sole 0.09 m long, from 0.03 m behind the ankle to 0.06 m ahead of it (a human foot's
    proportions, heel behind the ankle, scaled to the 0.4 m leg); its contact geom is a capsule of
    radius 0.01 m along the sole, so heel and toe are rounded and touch the floor at two points (a
    flat sole between them); the touch sensor's site is a box around the whole sole;
  * ankles: hinges, dorsiflexion positive (toe up; 0 = sole perpendicular to the shank, as the
    demonstration's ankle angle), range -0.6 .. 0.6 rad (a human's about -0.5 .. 0.35 rad, a little wider
    so the joint limit does not cut the learned cycle); direct drive like the hips (gear 1), with the
    same +-1.5 Nm motor limit (robot.motor_torque_limit_nm); PD gains pd.kp_ankle, pd.kd_ankle;
  * hips: range -1.5 .. 1.5 rad, direct drive; knees: [0, 2.5] rad (no hyperextension), the 2:1
    transmission (robot.knee_gear), as the 5-link's;
  * the boom: the same three joints on the torso as biped5.xml (slide x, slide z, pitch rooty),
    configured by robot.boom; joint damping and armature the 5-link's defaults.
  Angles: hip and knee flexion positive, ankle dorsiflexion positive; torso pitch positive = leaning forward.
  Only the soles collide, with the floor. 1 ms step, implicitfast.
-->
<mujoco model="biped7">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast" gravity="0 0 -9.81"/>
  <visual>
    <global offwidth="960" offheight="540"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.6 0.6 0.6" specular="0.1 0.1 0.1"/>
  </visual>
  <default>
    <joint damping="0.01" armature="0.0005"/>
    <geom contype="0" conaffinity="0" rgba="0.3 0.45 0.75 1"/>
    <default class="sole">
      <geom type="capsule" size="0.01" contype="1" conaffinity="1" friction="1.0 0.005 0.0001"
            solref="0.004 1" solimp="0.9 0.95 0.001" rgba="0.15 0.15 0.15 1"/>
    </default>
  </default>

  <!-- bipedcli's robot description (bipedcli/robot/description.py): each leg's joints by kind, from the
       torso down (each actuator has its joint's name), and its foot (touch sensor, site and geom);
       the boom's joints and the torso body. -->
  <custom>
    <text name="bipedcli.legs" data="L: hip=hip_l knee=knee_l ankle=ankle_l foot=foot_l; R: hip=hip_r knee=knee_r ankle=ankle_r foot=foot_r"/>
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
          <inertial pos="0 0 -0.0875" mass="0.05" diaginertia="0.00013 0.00013 0.00001"/>
          <geom name="shank_l" type="capsule" fromto="0 0 0 0 0 -0.175" size="0.01" rgba="0.2 0.5 0.85 1"/>
          <body name="foot_l" pos="0 0 -0.175">
            <joint name="ankle_l" type="hinge" axis="0 -1 0" range="-0.6 0.6"/>
            <inertial pos="0.015 0 -0.015" mass="0.05" diaginertia="0.00001 0.000035 0.000035"/>
            <geom name="foot_l" class="sole" fromto="-0.02 0 -0.015 0.05 0 -0.015"/>
            <site name="foot_l" type="box" pos="0.015 0 -0.015" size="0.05 0.02 0.016"/>
          </body>
        </body>
      </body>
      <body name="thigh_r" pos="0 -0.04 0">
        <joint name="hip_r" type="hinge" axis="0 -1 0" range="-1.5 1.5"/>
        <inertial pos="0 0 -0.1" mass="0.43" diaginertia="0.0015 0.0015 0.0001"/>
        <geom name="thigh_r" type="capsule" fromto="0 0 0 0 0 -0.2" size="0.015" rgba="0.85 0.35 0.35 1"/>
        <body name="shank_r" pos="0 0 -0.2">
          <joint name="knee_r" type="hinge" axis="0 1 0" range="0 2.5"/>
          <inertial pos="0 0 -0.0875" mass="0.05" diaginertia="0.00013 0.00013 0.00001"/>
          <geom name="shank_r" type="capsule" fromto="0 0 0 0 0 -0.175" size="0.01" rgba="0.85 0.35 0.35 1"/>
          <body name="foot_r" pos="0 0 -0.175">
            <joint name="ankle_r" type="hinge" axis="0 -1 0" range="-0.6 0.6"/>
            <inertial pos="0.015 0 -0.015" mass="0.05" diaginertia="0.00001 0.000035 0.000035"/>
            <geom name="foot_r" class="sole" fromto="-0.02 0 -0.015 0.05 0 -0.015"/>
            <site name="foot_r" type="box" pos="0.015 0 -0.015" size="0.05 0.02 0.016"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Each joint's low-gain PD servo as a MuJoCo actuator (as in biped5.xml): at the joint
       tau = kp (y - q) + kd (dy/dt - dq/dt), clipped by forcerange to the motor limit. The gains, the knee
       gear and the limit below are placeholders: bipedcli sets them from the config (pd.*, robot.*). -->
  <actuator>
    <general name="hip_l" joint="hip_l" gear="1" gaintype="fixed" gainprm="1" biastype="affine" biasprm="0 -8 -0.09" forcerange="-1.5 1.5" ctrllimited="false"/>
    <general name="knee_l" joint="knee_l" gear="2" gaintype="fixed" gainprm="1" biastype="affine" biasprm="0 -1.8 -0.006" forcerange="-1.5 1.5" ctrllimited="false"/>
    <general name="ankle_l" joint="ankle_l" gear="1" gaintype="fixed" gainprm="1" biastype="affine" biasprm="0 -2 -0.02" forcerange="-1.5 1.5" ctrllimited="false"/>
    <general name="hip_r" joint="hip_r" gear="1" gaintype="fixed" gainprm="1" biastype="affine" biasprm="0 -8 -0.09" forcerange="-1.5 1.5" ctrllimited="false"/>
    <general name="knee_r" joint="knee_r" gear="2" gaintype="fixed" gainprm="1" biastype="affine" biasprm="0 -1.8 -0.006" forcerange="-1.5 1.5" ctrllimited="false"/>
    <general name="ankle_r" joint="ankle_r" gear="1" gaintype="fixed" gainprm="1" biastype="affine" biasprm="0 -2 -0.02" forcerange="-1.5 1.5" ctrllimited="false"/>
  </actuator>

  <sensor>
    <touch name="foot_l" site="foot_l"/>
    <touch name="foot_r" site="foot_r"/>
  </sensor>
</mujoco>
