<?xml version="1.0"?>
<!--
  A wide mecanum cart: a chassis 0.6 m deep (x, front) and 1.4 m wide (y,
  left), 0.3 m tall, on four mecanum wheels (radius 0.08 m) at
  (+-0.2, +-0.55) m, axles along y. fpm_drake reads the wheel layout from the
  joints (fpm_drake.robot_model): a joint named *wheel* is a wheel, and
  "mecanum" in its name puts its rollers at 45 degrees to the axle, mounted
  the standard way. Each axle points along -y, so a positive wheel speed
  drives forward. Only the chassis has collision geometry; the wheels stay
  inside its outline. The chassis frame's origin is on the floor under the
  centre; the base rides a PlanarJoint added in code.
-->
<robot name="mecanum_cart" xmlns:drake="http://drake.mit.edu">
  <link name="chassis">
    <inertial>
      <origin xyz="0 0 0.250" rpy="0 0 0"/>
      <mass value="40.0"/>
      <inertia ixx="6.8333" iyy="1.5000" izz="7.7333" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision name="chassis_collision">
      <origin xyz="0 0 0.250" rpy="0 0 0"/>
      <geometry><box size="0.6 1.4 0.3"/></geometry>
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
      <geometry><box size="0.6 1.4 0.3"/></geometry>
      <material name="body"><color rgba="0.25 0.6 0.35 1"/></material>
    </visual>
    <visual name="front_marker">
      <origin xyz="0.270 0 0.410" rpy="0 0 0"/>
      <geometry><box size="0.06 0.3 0.02"/></geometry>
      <material name="marker"><color rgba="0.9 0.3 0.1 1"/></material>
    </visual>
  </link>
  <link name="wheel_front_left_mecanum">
    <inertial>
      <mass value="0.8"/>
      <inertia ixx="0.001520" iyy="0.001520" izz="0.002560" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual name="wheel_front_left_mecanum_visual">
      <geometry><cylinder radius="0.08" length="0.06"/></geometry>
      <material name="tyre"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <visual name="wheel_front_left_mecanum_spoke">
      <origin xyz="0 0 0.031" rpy="0 0 0"/>
      <geometry><box size="0.128 0.012 0.002"/></geometry>
      <material name="spoke"><color rgba="0.95 0.8 0.1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_front_left_mecanum_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_front_left_mecanum"/>
    <origin xyz="0.200000 0.550000 0.080000" rpy="1.570796 0.000000 0.000000"/>
    <axis xyz="0 0 1"/>
    <limit effort="100"/>
  </joint>
  <link name="wheel_front_right_mecanum">
    <inertial>
      <mass value="0.8"/>
      <inertia ixx="0.001520" iyy="0.001520" izz="0.002560" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual name="wheel_front_right_mecanum_visual">
      <geometry><cylinder radius="0.08" length="0.06"/></geometry>
      <material name="tyre"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <visual name="wheel_front_right_mecanum_spoke">
      <origin xyz="0 0 0.031" rpy="0 0 0"/>
      <geometry><box size="0.128 0.012 0.002"/></geometry>
      <material name="spoke"><color rgba="0.95 0.8 0.1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_front_right_mecanum_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_front_right_mecanum"/>
    <origin xyz="0.200000 -0.550000 0.080000" rpy="1.570796 0.000000 0.000000"/>
    <axis xyz="0 0 1"/>
    <limit effort="100"/>
  </joint>
  <link name="wheel_back_left_mecanum">
    <inertial>
      <mass value="0.8"/>
      <inertia ixx="0.001520" iyy="0.001520" izz="0.002560" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual name="wheel_back_left_mecanum_visual">
      <geometry><cylinder radius="0.08" length="0.06"/></geometry>
      <material name="tyre"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <visual name="wheel_back_left_mecanum_spoke">
      <origin xyz="0 0 0.031" rpy="0 0 0"/>
      <geometry><box size="0.128 0.012 0.002"/></geometry>
      <material name="spoke"><color rgba="0.95 0.8 0.1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_back_left_mecanum_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_back_left_mecanum"/>
    <origin xyz="-0.200000 0.550000 0.080000" rpy="1.570796 0.000000 0.000000"/>
    <axis xyz="0 0 1"/>
    <limit effort="100"/>
  </joint>
  <link name="wheel_back_right_mecanum">
    <inertial>
      <mass value="0.8"/>
      <inertia ixx="0.001520" iyy="0.001520" izz="0.002560" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual name="wheel_back_right_mecanum_visual">
      <geometry><cylinder radius="0.08" length="0.06"/></geometry>
      <material name="tyre"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <visual name="wheel_back_right_mecanum_spoke">
      <origin xyz="0 0 0.031" rpy="0 0 0"/>
      <geometry><box size="0.128 0.012 0.002"/></geometry>
      <material name="spoke"><color rgba="0.95 0.8 0.1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_back_right_mecanum_joint" type="continuous">
    <parent link="chassis"/>
    <child link="wheel_back_right_mecanum"/>
    <origin xyz="-0.200000 -0.550000 0.080000" rpy="1.570796 0.000000 0.000000"/>
    <axis xyz="0 0 1"/>
    <limit effort="100"/>
  </joint>
</robot>
