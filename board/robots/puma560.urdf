<?xml version="1.0"?>
<!-- The PUMA 560 as ntrfc's built-in arm "puma560" (firmware/include/ntrfc/robots.hpp): Corke's
     standard DH (Robotics Toolbox, mdl_puma560; joint limits from Wang and Chen 1991) written as
     URDF joints: joint i's origin is Tx(a_{i-1}) Rx(alpha_{i-1}) Tz(d_i), its axis z (the base on
     the floor: d1 = 0.672 m). Rate limits are the laboratory's amplifiers (90 deg/s arm, 180 deg/s
     wrist); masses, viscous and Coulomb friction are Armstrong, Khatib and Burdick (1986) as in
     Corke with a 10 kg turret, effort limits ours; the inertia tensors are placeholders (the
     6-dof laboratory builds its own from capsules). ntrfc reads base_link -> link_6 (tip_link),
     the sensor "ft_sensor" and the paper's peg holder "tool". -->
<robot name="puma560">
  <link name="base_link"/>
  <link name="link_1">
    <inertial><mass value="10.0"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <link name="link_2">
    <inertial><mass value="17.4"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <link name="link_3">
    <inertial><mass value="4.8"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
  </link>
  <link name="link_4">
    <inertial><mass value="0.82"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="link_5">
    <inertial><mass value="0.34"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>
  <link name="link_6">
    <inertial><mass value="0.09"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="ft_sensor"/>
  <link name="tool"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.672" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" velocity="1.5708" effort="150"/>
    <dynamics damping="5.8" friction="26.0"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.7853981633974483" upper="3.9269908169872414" velocity="1.5708" effort="250"/>
    <dynamics damping="9.5" friction="10.6"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0.4318 0 0.15005" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.9269908169872414" upper="0.7853981633974483" velocity="1.5708" effort="150"/>
    <dynamics damping="3.98" friction="6.36"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0.0203 0.4318 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.9198621771937625" upper="2.9670597283903604" velocity="3.1416" effort="60"/>
    <dynamics damping="0.412" friction="1.07"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" velocity="3.1416" effort="60"/>
    <dynamics damping="0.427" friction="0.853"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" velocity="3.1416" effort="60"/>
    <dynamics damping="0.216" friction="0.555"/>
  </joint>
  <!-- The flange is link_6 (a_6 = alpha_6 = 0); the sensor on it and the paper's peg holder. -->
  <joint name="ft_sensor_mount" type="fixed">
    <parent link="link_6"/><child link="ft_sensor"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="link_6"/><child link="tool"/>
    <origin xyz="-0.2 0 -0.08" rpy="0 0 3.14159265358979"/>
  </joint>
</robot>
