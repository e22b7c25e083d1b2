<?xml version="1.0"?>
<!--
  4-link sagittal-plane human for push recovery (Neumann 2011, Section 5.1: "an ankle, a knee,
  a hip and a shoulder joint"): shank, thigh, trunk-head and arms.

  Anthropometry: Winter, D. A. (2009) "Biomechanics and Motor Control of Human Movement",
  4th ed., Table 4.1 (mass fractions, COM location and radius of gyration as fractions of the
  segment length L) and Fig. 4.1 (segment lengths as fractions of body height H), for a 70 kg,
  H = 1.75 m adult; left and right segments are lumped into one planar link.
    shank (2 x "leg", ankle 0.039 H to knee 0.285 H, L = 0.4305 m): 6.51 kg,
      COM 0.567 L = 0.2441 m above the ankle, rho_cm 0.302 L -> I_cm 0.1100 kg m^2.
    thigh (2 x "thigh", knee to hip 0.530 H, L = 0.4288 m): 14.0 kg,
      COM 0.433 L below the hip = 0.2431 m above the knee, rho_cm 0.323 L -> I_cm 0.2685.
    trunk-head ("head, neck and trunk", hip to shoulder 0.818 H, L = 0.504 m): 0.578 M = 40.46 kg,
      COM 0.66 L = 0.3326 m above the hip, rho_cm 0.503 L -> I_cm 2.6003.
    arms (2 x "total arm", shoulder to wrist, (0.186 + 0.146) H = 0.581 m): 7.0 kg,
      COM 0.530 L = 0.3079 m from the shoulder, rho_cm 0.368 L -> I_cm 0.3200.
  Together 67.97 kg, as the 2-link model (the feet, 2.03 kg, are welded to the ground).

  Joint convention (world x forward, z up): the ankle and the hip rotate about +y (positive
  tilts the shank forward / flexes the hip); the knee and the shoulder rotate about -y, so
  that positive is knee flexion and shoulder flexion (arms raised forward). Angles are
  relative to the parent link; at q = 0 the robot stands upright with the arms hanging.

  vip:torque - actuator torque limits [N m] in the joint's sign convention:
    ankle [-89.3, +34.3]: centre of pressure between 0.05 m behind and 0.13 m in front of the
      ankle, times the body weight 70 * 9.81 N (reasons in two_link.urdf).
    knee, hip +-250 N m (both legs), shoulder +-60 N m (both arms): rounded down from published
      maximal voluntary isometric torques of adults (e.g. Anderson, Madigan & Nussbaum 2007,
      J. Biomech. 40:3105), since a push reaction does not reach maximal voluntary torque.
  vip:fall - fall limits [rad]. Ankle and hip: the paper's 2-link limits ([-0.4, 0.8] and
    [-0.1, 1.6]), so that a 2-link posture (knee straight) is judged alike. Knee [-0.1, 1.6]:
    0.1 rad of hyperextension like the hip's, and flexion up to a thigh about horizontal in a
    squat. Shoulder [-1.0, 3.0]: the anatomical range (about 60 deg of extension, 170 deg of
    flexion); leaving it is an injury, counted like a fall.
-->
<robot name="four_link" xmlns:vip="https://github.com/vip/plants">
  <link name="world"/>
  <link name="foot">
    <visual>
      <origin xyz="0.075 0 0.03415"/>
      <geometry><box size="0.26 0.10 0.0683"/></geometry>
      <material name="foot"><color rgba="0.35 0.35 0.35 1"/></material>
    </visual>
  </link>
  <joint name="ground_weld" type="fixed">
    <parent link="world"/>
    <child link="foot"/>
  </joint>

  <link name="shank">
    <inertial>
      <origin xyz="0 0 0.2441"/>
      <mass value="6.51"/>
      <inertia ixx="0.1100" iyy="0.1100" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.21525"/>
      <geometry><cylinder radius="0.05" length="0.4305"/></geometry>
      <material name="shank"><color rgba="0.20 0.35 0.70 1"/></material>
    </visual>
  </link>
  <joint name="ankle" type="continuous">
    <parent link="foot"/>
    <child link="shank"/>
    <origin xyz="0 0 0.0683"/>
    <axis xyz="0 1 0"/>
    <vip:torque lower="-89.271" upper="34.335"/>
    <vip:fall lower="-0.4" upper="0.8"/>
  </joint>

  <link name="thigh">
    <inertial>
      <origin xyz="0 0 0.2431"/>
      <mass value="14.0"/>
      <inertia ixx="0.2685" iyy="0.2685" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.2144"/>
      <geometry><cylinder radius="0.07" length="0.4288"/></geometry>
      <material name="thigh"><color rgba="0.25 0.45 0.80 1"/></material>
    </visual>
  </link>
  <joint name="knee" type="continuous">
    <parent link="shank"/>
    <child link="thigh"/>
    <origin xyz="0 0 0.4305"/>
    <axis xyz="0 -1 0"/>
    <vip:torque lower="-250" upper="250"/>
    <vip:fall lower="-0.1" upper="1.6"/>
  </joint>

  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0.3326"/>
      <mass value="40.46"/>
      <inertia ixx="2.6003" iyy="2.6003" izz="0.25" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.252"/>
      <geometry><box size="0.20 0.30 0.504"/></geometry>
      <material name="trunk"><color rgba="0.80 0.45 0.20 1"/></material>
    </visual>
    <visual>
      <!-- head (drawing only): a 0.1 m sphere whose top is at the body height H -->
      <origin xyz="0 0 0.7225"/>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="head"><color rgba="0.90 0.75 0.60 1"/></material>
    </visual>
  </link>
  <joint name="hip" type="continuous">
    <parent link="thigh"/>
    <child link="trunk"/>
    <origin xyz="0 0 0.4288"/>
    <axis xyz="0 1 0"/>
    <vip:torque lower="-250" upper="250"/>
    <vip:fall lower="-0.1" upper="1.6"/>
  </joint>

  <link name="arms">
    <inertial>
      <origin xyz="0 0 -0.3079"/>
      <mass value="7.0"/>
      <inertia ixx="0.3200" iyy="0.3200" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2905"/>
      <geometry><cylinder radius="0.04" length="0.581"/></geometry>
      <material name="arms"><color rgba="0.85 0.60 0.30 1"/></material>
    </visual>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="trunk"/>
    <child link="arms"/>
    <origin xyz="0 0 0.504"/>
    <axis xyz="0 -1 0"/>
    <vip:torque lower="-60" upper="60"/>
    <vip:fall lower="-1.0" upper="3.0"/>
  </joint>
</robot>
