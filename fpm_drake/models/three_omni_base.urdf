<?xml version="1.0"?>
<!--
  A three-omni-wheel base ("kiwi" drive): a chassis 0.45 m deep (x, front)
  and 0.9 m wide (y, left), 0.3 m tall, on three omni wheels (radius 0.05 m)
  at 0, 120 and 240 degrees around the centre, 0.21 m out, driving
  tangentially (axles radial). fpm_drake reads the wheel layout from the
  joints (fpm_drake.robot_model). Only the chassis has collision geometry;
  the chassis frame's origin is on the floor under the centre.
-->
<robot name="three_omni_base" xmlns:drake="http://drake.mit.edu">
  <link name="chassis">
    <inertial>
      <origin xyz="0 0 0.250" rpy="0 0 0"/>
      <mass value="15.0"/>
      <inertia ixx="1.1250" iyy="0.3656" izz="1.2656" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision name="chassis_collision">
      <origin xyz="0 0 0.250" rpy="0 0 0"/>
      <geometry><box size="0.45 0.9 0.3"/></geometry>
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
      <origin xyz="0 0 0.250" rpy="0 0 0"/>
      <geometry><box size="0.45 0.9 0.3"/></geometry>
      <material name="body"><color rgba="0.75 0.45 0.2 1"/></material>
    </visual>
    <visual name="front_marker">
      <origin xyz="0.195 0 0.410" rpy="0 0 0"/>
      <geometry><box size="0.06 0.3 0.02"/></geometry>
      <material name="marker"><color rgba="0.9 0.3 0.1 1"/></material>
    </visual>
  </link>
  <link name="wheel_front">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.000379" iyy="0.000379" izz="0.000625" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual name="wheel_front_visual">
      <geometry><cylinder radius="0.05" length="0.04"/></geometry>
      <material name="tyre"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <visual name="wheel_front_spoke">
      <origin xyz="0 0 0.021" rpy="0 0 0"/>
      <geometry><box size="0.080 0.012 0.002"/></geometry>
      <material name="spoke"><color rgba="0.95 0.8 0.1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_front_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_front"/>
    <origin xyz="0.210000 0.000000 0.050000" rpy="0.000000 1.570796 0.000000"/>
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
      <geometry><box size="0.080 0.012 0.002"/></geometry>
      <material name="spoke"><color rgba="0.95 0.8 0.1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_back_left_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_back_left"/>
    <origin xyz="-0.105000 0.181865 0.050000" rpy="0.000000 1.570796 2.094395"/>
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
      <geometry><box size="0.080 0.012 0.002"/></geometry>
      <material name="spoke"><color rgba="0.95 0.8 0.1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_back_right_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_back_right"/>
    <origin xyz="-0.105000 -0.181865 0.050000" rpy="0.000000 1.570796 -2.094395"/>
    <axis xyz="0 0 1"/>
    <limit effort="100"/>
  </joint>
</robot>
