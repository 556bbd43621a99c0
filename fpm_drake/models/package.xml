<?xml version="1.0"?>
<package format="2">
  <name>fpm_drake</name>
  <version>0.1.0</version>
  <description>Robot models of fpm_drake: wide_robot.urdf, a wide
  omnidirectional robot with four omni wheels (paper Fig. 10), and arm.urdf,
  an optional arm held out to one side (Fig. 1); mecanum_cart.urdf, a
  1.4 m x 0.6 m cart on four mecanum wheels; three_omni_base.urdf, a
  0.9 m x 0.45 m base on three omni wheels. Each is reached as
  package://fpm_drake/FILE.</description>
  <maintainer email="dev@fpm-drake.invalid">fpm_drake developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
