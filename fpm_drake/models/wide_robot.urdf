<?xml version="1.0"?>
<!--
  The wide omnidirectional robot of the paper (Fig. 10): a chassis 0.4 m deep
  (x, front) and 1.0 m wide (y, left), 0.3 m tall, on four omni wheels in an X
  layout. Wheel i sits at angle beta_i = (delta - pi/2, pi/2 - delta,
  pi/2 + delta, -pi/2 - delta) around the centre at distance R and drives
  tangentially (its axle points radially), which is the geometry of eq. (23).
  Here delta = pi/8 and R = 0.38 m; the wheel radius is 0.05 m.
  It is URDF, not SDFormat, only because Drake parses it in 0.4 ms where
  libsdformat takes 40-45 ms whatever the file (every diagram build pays it).
  fpm_drake reads delta, R and the wheel radius back from this file
  (fpm_drake.robot_model.wheel_layout), so they are written down only here.

  The chassis frame's origin is on the floor under the centre. The base is
  attached to the world by a PlanarJoint in code; rollers are not simulated.
  Only the chassis (and the optional arm, arm.urdf) have collision geometry;
  the wheels stay inside the chassis outline.
-->
<robot name="wide_robot" xmlns:drake="http://drake.mit.edu">
  <link name="chassis">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="20.0"/>
      <inertia ixx="1.8167" iyy="0.4167" izz="1.9333" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision name="chassis_collision">
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.4 1.0 0.3"/></geometry>
      <drake:proximity_properties>
        <drake:point_contact_stiffness value="2e5"/>
        <drake:hunt_crossley_dissipation value="2.0"/>
        <drake:mu_dynamic value="0.5"/>
        <drake:mu_static value="0.5"/>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="5e6"/>
        <drake:mesh_resolution_hint value="0.1"/>
      </drake:proximity_properties>
    </collision>
    <visual name="chassis_visual">
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.4 1.0 0.3"/></geometry>
      <material name="body"><color rgba="0.2 0.45 0.8 1"/></material>
    </visual>
    <visual name="front_marker">
      <origin xyz="0.17 0 0.41" rpy="0 0 0"/>
      <geometry><box size="0.06 0.3 0.02"/></geometry>
      <material name="marker"><color rgba="0.9 0.3 0.1 1"/></material>
    </visual>
  </link>
  <link name="wheel_front_right">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.000379" iyy="0.000379" izz="0.000625" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual name="wheel_front_right_visual">
      <geometry><cylinder radius="0.05" length="0.04"/></geometry>
      <material name="tyre"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <visual name="wheel_front_right_spoke">
      <origin xyz="0 0 0.021" rpy="0 0 0"/>
      <geometry><box size="0.08 0.012 0.002"/></geometry>
      <material name="spoke"><color rgba="0.95 0.8 0.1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_front_right_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_front_right"/>
    <origin xyz="0.145420 -0.351074 0.05" rpy="0 1.570796 -1.178097"/>
    <axis xyz="0 0 1"/>
    <limit effort="100"/>
  </joint>
  <link name="wheel_front_left">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.000379" iyy="0.000379" izz="0.000625" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual name="wheel_front_left_visual">
      <geometry><cylinder radius="0.05" length="0.04"/></geometry>
      <material name="tyre"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <visual name="wheel_front_left_spoke">
      <origin xyz="0 0 0.021" rpy="0 0 0"/>
      <geometry><box size="0.08 0.012 0.002"/></geometry>
      <material name="spoke"><color rgba="0.95 0.8 0.1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_front_left_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_front_left"/>
    <origin xyz="0.145420 0.351074 0.05" rpy="0 1.570796 1.178097"/>
    <axis xyz="0 0 1"/>
    <limit effort="100"/>
  </joint>
  <link name="wheel_back_left">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.000379" iyy="0.000379" izz="0.000625" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual name="wheel_back_left_visual">
      <geometry><cylinder radius="0.05" length="0.04"/></geometry>
      <material name="tyre"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <visual name="wheel_back_left_spoke">
      <origin xyz="0 0 0.021" rpy="0 0 0"/>
      <geometry><box size="0.08 0.012 0.002"/></geometry>
      <material name="spoke"><color rgba="0.95 0.8 0.1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_back_left_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_back_left"/>
    <origin xyz="-0.145420 0.351074 0.05" rpy="0 1.570796 1.963495"/>
    <axis xyz="0 0 1"/>
    <limit effort="100"/>
  </joint>
  <link name="wheel_back_right">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.000379" iyy="0.000379" izz="0.000625" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual name="wheel_back_right_visual">
      <geometry><cylinder radius="0.05" length="0.04"/></geometry>
      <material name="tyre"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <visual name="wheel_back_right_spoke">
      <origin xyz="0 0 0.021" rpy="0 0 0"/>
      <geometry><box size="0.08 0.012 0.002"/></geometry>
      <material name="spoke"><color rgba="0.95 0.8 0.1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_back_right_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_back_right"/>
    <origin xyz="-0.145420 -0.351074 0.05" rpy="0 1.570796 -1.963495"/>
    <axis xyz="0 0 1"/>
    <limit effort="100"/>
  </joint>
  <!-- An actuator per wheel joint (effort limit 100 N·m), as SDFormat gives one
       to every joint with an effort limit. -->
  <transmission name="wheel_front_right_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wheel_front_right_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="wheel_front_right_joint"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="wheel_front_left_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wheel_front_left_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="wheel_front_left_joint"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="wheel_back_left_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wheel_back_left_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="wheel_back_left_joint"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="wheel_back_right_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wheel_back_right_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="wheel_back_right_joint"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
</robot>
