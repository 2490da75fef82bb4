<?xml version="1.0"?>
<robot name="unclosed">
  <link name="base"/>
  <joint name="swing" type="revolute">
    <parent link="base"/>
