<?xml version="1.0"?>
<!-- A test arm, not a robot: 7 moving joints (a prismatic and two continuous among them) with
     fixed joints before the first, between moving joints and after the last; rotated origins and
     axes that are not unit length. tests/hal/test_urdf_arm.cpp and the KDL cross-check load it. -->
<robot name="folded_7dof">
  <link name="world"/>
  <link name="pedestal"/>
  <link name="base_link"/>
  <link name="l1"><inertial><mass value="3"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="l1_cover"><inertial><mass value="0.5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="l2"/><link name="l3"/><link name="l3a"/><link name="l3b"/><link name="l4"/>
  <link name="l5"/><link name="l6"/><link name="l7"/>
  <link name="flange"/><link name="ft"/><link name="ft_cap"/><link name="tcp"/>
  <link name="camera"/>
  <joint name="world_pedestal" type="fixed"><parent link="world"/><child link="pedestal"/><origin xyz="1 2 0"/></joint>
  <joint name="pedestal_base" type="fixed"><parent link="pedestal"/><child link="base_link"/><origin xyz="0 0 0.3" rpy="0 0 0.5"/></joint>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/>
    <origin xyz="0.01 0.02 0.2" rpy="0.1 -0.2 0.3"/><axis xyz="0 0 2"/>
    <limit lower="-2.9" upper="2.9" velocity="2.0" effort="87"/><dynamics damping="1.5" friction="0.3"/></joint>
  <joint name="j1_cover" type="fixed"><parent link="l1"/><child link="l1_cover"/><origin xyz="0 0.05 0"/></joint>
  <joint name="j2" type="revolute"><parent link="l1_cover"/><child link="l2"/>
    <origin xyz="0 -0.05 0.1" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="1.7" velocity="2.0" effort="87"/></joint>
  <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 -0.3 0" rpy="1.5707963267948966 0 0"/><axis xyz="0.6 0 0.8"/></joint>
  <joint name="j3a" type="fixed"><parent link="l3"/><child link="l3a"/><origin xyz="0.08 0 0.1" rpy="0.2 0.3 -0.4"/></joint>
  <joint name="j3b" type="fixed"><parent link="l3a"/><child link="l3b"/><origin xyz="0 0.02 0" rpy="0 0 1"/></joint>
  <joint name="j4" type="prismatic"><parent link="l3b"/><child link="l4"/>
    <origin xyz="0.05 0 0.2"/><axis xyz="1 1 0"/>
    <limit lower="-0.1" upper="0.25" velocity="0.5" effort="300"/></joint>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/>
    <origin xyz="0 0 0.25" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.6" effort="12"/></joint>
  <joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/>
    <origin xyz="0.088 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-0.1" upper="3.7" velocity="2.6" effort="12"/></joint>
  <joint name="j7" type="continuous"><parent link="l6"/><child link="l7"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="l7_flange" type="fixed"><parent link="l7"/><child link="flange"/><origin xyz="0 0 0.05" rpy="0 0 -0.785398163397448"/></joint>
  <joint name="flange_ft" type="fixed"><parent link="flange"/><child link="ft"/><origin xyz="0 0 0.01" rpy="3.14159265358979 0 0"/></joint>
  <joint name="ft_cap" type="fixed"><parent link="ft"/><child link="ft_cap"/><origin xyz="0 0 -0.03"/></joint>
  <joint name="cap_tcp" type="fixed"><parent link="ft_cap"/><child link="tcp"/><origin xyz="0.02 0 -0.1" rpy="0.3 0.2 0.1"/></joint>
  <!-- A branch off the chain: ignored. -->
  <joint name="camera_mount" type="revolute"><parent link="l3"/><child link="camera"/>
    <origin xyz="0 0.1 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>
