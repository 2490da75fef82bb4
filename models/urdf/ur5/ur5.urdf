<?xml version="1.0"?>
<!-- Written by models/urdf/make_models.py: a UR5 as xyz/rpy joint origins. -->
<robot name="ur5">
  <material name="ur_blue"><color rgba="0.45 0.65 0.85 1"/></material>
  <material name="ur_grey"><color rgba="0.72 0.72 0.74 1"/></material>
  <link name="world"/>
  <link name="base_link">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://arkin_ur5/meshes/base.stl"/></geometry><material name="ur_grey"/></visual>
    <inertial><origin xyz="0 0 0.03" rpy="0 0 0"/><mass value="4.0"/>
      <inertia ixx="0.00809033" ixy="0" ixz="0" iyy="0.00809033" iyz="0" izz="0.01125"/></inertial>
  </link>
  <link name="shoulder_link">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://arkin_ur5/meshes/shoulder.dae"/></geometry><material name="ur_blue"/></visual>
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="3.7"/>
      <inertia ixx="0.0130992" ixy="0" ixz="0" iyy="0.0130992" iyz="0" izz="0.00666"/></inertial>
  </link>
  <link name="upper_arm_link">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://arkin_ur5/meshes/upper_arm.obj"/></geometry><material name="ur_grey"/></visual>
    <collision><origin xyz="0 0 0.2125" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.425"/></geometry></collision>
    <inertial><origin xyz="0 0 0.28" rpy="0 0 0"/><mass value="8.393"/>
      <inertia ixx="0.132451" ixy="0" ixz="0" iyy="0.132451" iyz="0" izz="0.012237"/></inertial>
  </link>
  <link name="forearm_link">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://arkin_ur5/meshes/forearm_mm.stl" scale="0.001 0.001 0.001"/></geometry><material name="ur_grey"/></visual>
    <inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="2.275"/>
      <inertia ixx="0.0312168" ixy="0" ixz="0" iyy="0.0312168" iyz="0" izz="0.004095"/></inertial>
  </link>
  <link name="wrist_1_link">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://arkin_ur5/meshes/wrist_1.dae"/></geometry><material name="ur_blue"/></visual>
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0021942" iyz="0" izz="0.0025599"/></inertial>
  </link>
  <link name="wrist_2_link">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://arkin_ur5/meshes/wrist_2.stl"/></geometry><material name="ur_blue"/></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://arkin_ur5/meshes/wrist_2.stl"/></geometry></collision>
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/></inertial>
  </link>
  <link name="wrist_3_link">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://arkin_ur5/meshes/wrist_3.obj"/></geometry><material name="ur_grey"/></visual>
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1879"/>
      <inertia ixx="8.46959e-05" ixy="0" ixz="0" iyy="0.000132117" iyz="0" izz="8.46959e-05"/></inertial>
  </link>
  <link name="tool0"/>
  <joint name="world_joint" type="fixed"><parent link="world"/><child link="base_link"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.570796326794897 0"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.570796326794897 0"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="tool0_fixed_joint" type="fixed"><parent link="wrist_3_link"/><child link="tool0"/><origin xyz="0 0.0823 0" rpy="-1.570796326794897 0 0"/></joint>
</robot>
