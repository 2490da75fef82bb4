<?xml version="1.0"?>
<package format="3">
  <name>arkin_ur5</name>
  <version>0.1.0</version>
  <description>UR5 from the published DH parameters, meshes made by arkin</description>
  <maintainer email="dev@arkin.invalid">arkin</maintainer>
  <license>Apache-2.0</license>
</package>
