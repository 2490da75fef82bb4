<?xml version="1.0"?>
<!-- Written by models/urdf/make_models.py: a KR 6 R900-class arm. -->
<robot name="kr6">
  <material name="kuka_orange"><color rgba="0.95 0.45 0.05 1"/></material>
  <material name="kuka_black"><color rgba="0.12 0.12 0.12 1"/></material>
  <link name="base_link">
    <visual><geometry><mesh filename="meshes/base.obj"/></geometry><material name="kuka_black"/></visual>
  </link>
  <link name="link_1">
    <visual><geometry><mesh filename="package://arkin_kr6/meshes/link_1.stl"/></geometry><material name="kuka_orange"/></visual>
    <inertial><origin xyz="0 0 0.2" rpy="0 0 0"/><mass value="12.0"/>
      <inertia ixx="0.19" ixy="0" ixz="0" iyy="0.19" iyz="0" izz="0.06"/></inertial>
  </link>
  <link name="link_2">
    <visual><geometry><mesh filename="package://arkin_kr6/meshes/link_2.dae"/></geometry><material name="kuka_orange"/></visual>
    <inertial><origin xyz="0 0.13 0.22" rpy="0 0 0"/><mass value="9.0"/>
      <inertia ixx="0.163369" ixy="0" ixz="0" iyy="0.163369" iyz="0" izz="0.0162"/></inertial>
  </link>
  <link name="link_3">
    <visual><geometry><mesh filename="package://arkin_kr6/meshes/link_3.stl"/></geometry><material name="kuka_orange"/></visual>
    <inertial><origin xyz="0.03 0 0.02" rpy="0 0 0"/><mass value="6.0"/>
      <inertia ixx="0.02355" ixy="0" ixz="0" iyy="0.0147" iyz="0" izz="0.02355"/></inertial>
  </link>
  <link name="link_4">
    <visual><geometry><mesh filename="package://arkin_kr6/meshes/link_4.obj"/></geometry><material name="kuka_orange"/></visual>
    <inertial><origin xyz="0.2 0 0" rpy="0 0 0"/><mass value="3.0"/>
      <inertia ixx="0.0030375" ixy="0" ixz="0" iyy="0.0415188" iyz="0" izz="0.0415188"/></inertial>
  </link>
  <link name="link_5">
    <visual><geometry><mesh filename="package://arkin_kr6/meshes/link_5.stl"/></geometry><material name="kuka_orange"/></visual>
    <inertial><origin xyz="0.02 0 0" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.00185" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.00185"/></inertial>
  </link>
  <link name="link_6">
    <visual><geometry><mesh filename="package://arkin_kr6/meshes/link_6.obj"/></geometry><material name="kuka_black"/></visual>
    <inertial><origin xyz="0.006 0 0" rpy="0 0 0"/><mass value="0.3"/>
      <inertia ixx="0.000135" ixy="0" ixz="0" iyy="7.11e-05" iyz="0" izz="7.11e-05"/></inertial>
  </link>
  <link name="tool0"/>
  <joint name="joint_a1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="200" velocity="6.28"/>
    <dynamics damping="0.5"/>
  </joint>
  <joint name="joint_a2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.025 0 0.400" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.745" upper="2.356" effort="200" velocity="5.23"/>
    <dynamics damping="0.5"/>
  </joint>
  <joint name="joint_a3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.455" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="2.723" effort="120" velocity="6.28"/>
    <dynamics damping="0.3"/>
  </joint>
  <joint name="joint_a4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0.0 0 0.035" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.229" upper="3.229" effort="40" velocity="6.63"/>
    <dynamics damping="0.02"/>
  </joint>
  <joint name="joint_a5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0.420 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="2.094" effort="40" velocity="5.93"/>
    <dynamics damping="0.02"/>
  </joint>
  <joint name="joint_a6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0.080 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-6.109" upper="6.109" effort="20" velocity="12.57"/>
    <dynamics damping="0.002"/>
  </joint>
  <joint name="flange" type="fixed"><parent link="link_6"/><child link="tool0"/><origin xyz="0.012 0 0" rpy="0 0 0"/></joint>
</robot>
