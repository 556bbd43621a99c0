<?xml version="1.0"?>
<!--
  An arm held straight out to the side (paper Fig. 1): a 0.08 m x 0.35 m x
  0.08 m box whose frame "arm_root" is welded to the chassis side at the
  shoulder (y = +/-0.45 m, z = 0.35 m) by fpm_drake.robot_model. It reaches
  0.30 m beyond the chassis and has collision geometry, so the capsule fitted
  to the body becomes asymmetric (CL != CR).
-->
<robot name="arm" xmlns:drake="http://drake.mit.edu">
  <link name="arm_root">
    <inertial>
      <origin xyz="0 0.175 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0107" iyy="0.00107" izz="0.0107" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision name="arm_collision">
      <origin xyz="0 0.175 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.35 0.08"/></geometry>
      <drake:proximity_properties>
        <drake:point_contact_stiffness value="2e5"/>
        <drake:hunt_crossley_dissipation value="2.0"/>
        <drake:mu_dynamic value="0.5"/>
        <drake:mu_static value="0.5"/>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="5e6"/>
        <drake:mesh_resolution_hint value="0.05"/>
      </drake:proximity_properties>
    </collision>
    <visual name="arm_visual">
      <origin xyz="0 0.175 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.35 0.08"/></geometry>
      <material name="arm"><color rgba="0.85 0.85 0.85 1"/></material>
    </visual>
  </link>
</robot>
