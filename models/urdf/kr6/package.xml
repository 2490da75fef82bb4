<?xml version="1.0"?>
<package format="3">
  <name>arkin_kr6</name>
  <version>0.1.0</version>
  <description>A KR 6 R900-class 6R arm with a spherical wrist, meshes made by arkin</description>
  <maintainer email="dev@arkin.invalid">arkin</maintainer>
  <license>Apache-2.0</license>
</package>
