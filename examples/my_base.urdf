<?xml version="1.0"?>
<!--
  A user's own base, not one of fpm_drake's: 0.45 m deep, 1.1 m wide, on four
  omni wheels in a "+" (front, left, back, right), axles radial. Nothing in
  it is fpm_drake's but the convention: the root link is the chassis, a
  revolute joint named *wheel* is a wheel (examples/own_robot.py).
-->
<robot name="my_base">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.25"/><mass value="18"/>
      <inertia ixx="1.95" iyy="0.44" izz="2.12" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.25"/><geometry><box size="0.45 1.1 0.3"/></geometry></collision>
    <visual><origin xyz="0 0 0.25"/><geometry><box size="0.45 1.1 0.3"/></geometry>
      <material name="grey"><color rgba="0.6 0.6 0.65 1"/></material></visual>
  </link>
  <link name="front_wheel">
    <inertial><mass value="0.5"/><inertia ixx="0.000379" iyy="0.000379" izz="0.000625" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.05" length="0.04"/></geometry></visual>
  </link>
  <joint name="front_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="front_wheel"/>
    <origin xyz="0.15 0.0 0.05" rpy="0 1.570796 0.000000"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="left_wheel">
    <inertial><mass value="0.5"/><inertia ixx="0.000379" iyy="0.000379" izz="0.000625" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.05" length="0.04"/></geometry></visual>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0.0 0.45 0.05" rpy="0 1.570796 1.570796"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="back_wheel">
    <inertial><mass value="0.5"/><inertia ixx="0.000379" iyy="0.000379" izz="0.000625" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.05" length="0.04"/></geometry></visual>
  </link>
  <joint name="back_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="back_wheel"/>
    <origin xyz="-0.15 0.0 0.05" rpy="0 1.570796 3.141593"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="right_wheel">
    <inertial><mass value="0.5"/><inertia ixx="0.000379" iyy="0.000379" izz="0.000625" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.05" length="0.04"/></geometry></visual>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0.0 -0.45 0.05" rpy="0 1.570796 -1.570796"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
