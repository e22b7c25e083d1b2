<?xml version="1.0"?>
<!--
  2-link sagittal-plane human for push recovery (Neumann 2011, Section 5.1; the model of
  Atkeson & Stephens 2007: ankle and hip joints).

  Anthropometry: Winter, D. A. (2009) "Biomechanics and Motor Control of Human Movement",
  4th ed., Table 4.1 (segment mass fractions, centre-of-mass location and radius of gyration
  as fractions of segment length) and Fig. 4.1 (segment lengths as fractions of body height H),
  for a 70 kg, H = 1.75 m adult. Both legs (and both arms) are lumped into one planar link.
    ankle height 0.039 H = 0.0683 m; knee 0.285 H; hip (greater trochanter) 0.530 H;
    shoulder (glenohumeral) 0.818 H.
    legs (2 x shank + 2 x thigh, ankle to hip, 0.491 H = 0.8593 m):
      shank 2 x 0.0465 M = 6.51 kg, COM 0.567 L from ankle, rho_cm 0.302 L;
      thigh 2 x 0.100 M = 14.0 kg, COM 0.433 L below hip, rho_cm 0.323 L;
      combined (parallel-axis theorem): 20.51 kg, COM 0.5373 m above ankle, I_cm 1.1983 kg m^2.
    trunk-head-arms (HAT, hip to shoulder, 0.288 H = 0.504 m): 0.678 M = 47.46 kg,
      COM 0.626 L = 0.3155 m above hip, rho_cm 0.496 L -> I_cm 2.9659 kg m^2.
  The feet (2 x 0.0145 M = 2.03 kg) are welded to the ground and carry no dynamics.

  Joint convention: rotation about +y (world x forward, z up), so a positive angle tilts a link
  forward (in the direction of the push). Hip angle is relative to the legs (flexion positive).

  vip:torque - actuator torque limits [N m], in the joint's sign convention:
    ankle: the centre of pressure (COP) can move from the heel, 0.05 m behind the ankle, to
      0.13 m in front of it, so tau = -x_cop * m g with m g = 70 * 9.81 N:
      tau in [-0.13, +0.05] * m g * 1 m = [-89.3, +34.3] N m (negative = plantar flexion,
      which pulls the body backward). 0.13 m is about 90 % of the distance from the ankle to
      the metatarsal heads (0.73 of Winter's foot length 0.152 H = 0.266 m, less the 0.05 m
      from heel to ankle): with a flat foot the COP cannot be held at the very edge of the
      support. (With 0.15 m, an LQR recovers every push up to 26 N s at the shoulder, so the
      paper's largest push of 25 N s would need no strategy at all.)
    hip: +-250 N m for both legs together, rounded down from published maximal voluntary
      isometric hip torques of adults (e.g. Anderson, Madigan & Nussbaum 2007, J. Biomech.
      40:3105), since a reaction to a push does not reach maximal voluntary torque.
  vip:fall - the paper's fall limits: the episode ends when the ankle leaves [-0.4, 0.8] rad or
    the hip leaves [-0.1, 1.6] rad (Section 5.1).
-->
<robot name="two_link" xmlns:vip="https://github.com/vip/plants">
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

  <link name="legs">
    <inertial>
      <origin xyz="0 0 0.5373"/>
      <mass value="20.51"/>
      <inertia ixx="1.1983" iyy="1.1983" izz="0.05" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.42965"/>
      <geometry><cylinder radius="0.06" length="0.8593"/></geometry>
      <material name="legs"><color rgba="0.20 0.35 0.70 1"/></material>
    </visual>
  </link>
  <joint name="ankle" type="continuous">
    <parent link="foot"/>
    <child link="legs"/>
    <origin xyz="0 0 0.0683"/>
    <axis xyz="0 1 0"/>
    <vip:torque lower="-89.271" upper="34.335"/>
    <vip:fall lower="-0.4" upper="0.8"/>
  </joint>

  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0.3155"/>
      <mass value="47.46"/>
      <inertia ixx="2.9659" iyy="2.9659" izz="0.3" ixy="0" ixz="0" iyz="0"/>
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
    <parent link="legs"/>
    <child link="trunk"/>
    <origin xyz="0 0 0.8593"/>
    <axis xyz="0 1 0"/>
    <vip:torque lower="-250" upper="250"/>
    <vip:fall lower="-0.1" upper="1.6"/>
  </joint>
</robot>
