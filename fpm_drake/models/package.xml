<?xml version="1.0"?>
<package format="2">
  <name>fpm_drake</name>
  <version>0.1.0</version>
  <description>Robot models of fpm_drake: a wide omnidirectional robot with four
  omni wheels (paper Fig. 10) and an optional arm held out to one side (Fig. 1).</description>
  <maintainer email="dev@fpm-drake.invalid">fpm_drake developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
