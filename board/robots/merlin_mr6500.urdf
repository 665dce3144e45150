<?xml version="1.0"?>
<!-- The Merlin MR6500 of the paper's section 4, as ntrfc's built-in arm "merlin_mr6500"
     (firmware/include/ntrfc/arms.hpp; docs/robots.md). UNOFFICIAL: the joint origins and axes are
     a community description's (NWalker4483/merlin, merlin_description.urdf.xacro), measured by
     its authors, not factory data. J1 and J5 limits are that description's; the J2, J3, J4 and J6
     limits are ours (it makes those joints continuous). Rate limits are the laboratory's
     amplifiers (90 deg/s arm, 180 deg/s wrist). Masses, viscous and Coulomb friction and the
     effort limits are the PUMA 560's published estimates the 6-dof laboratory uses
     (docs/sim-6dof.md); the inertia tensors are placeholders (the laboratory builds its own from
     capsules). ntrfc reads: base_link -> link_6 (tip_link), the sensor "ft_sensor" and the peg
     holder "tool" (the control frame {M} of the paper's section 4). -->
<robot name="merlin_mr6500">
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
    <origin xyz="0 0 0.822325" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-4.537856" upper="0.523599" velocity="1.5708" effort="150"/>
    <dynamics damping="5.80" friction="26.0"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 -0.1778 0.357907" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.356194" upper="2.356194" velocity="1.5708" effort="250"/>
    <dynamics damping="9.50" friction="10.6"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 -0.2032 -0.441452" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.356194" upper="2.356194" velocity="1.5708" effort="150"/>
    <dynamics damping="3.98" friction="6.36"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="-0.3556 0.0762 0" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="-3.141593" upper="3.141593" velocity="3.1416" effort="60"/>
    <dynamics damping="0.412" friction="1.07"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="-0.082296 0 -0.045846" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-1.570796" upper="1.570796" velocity="3.1416" effort="60"/>
    <dynamics damping="0.427" friction="0.853"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="-0.0889 0 0.045846" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.141593" upper="3.141593" velocity="3.1416" effort="60"/>
    <dynamics damping="0.216" friction="0.555"/>
  </joint>
  <!-- The wrist F/T sensor sits on the flange; the paper's L-shaped peg holder: the tool point
       0.2 m back and 0.08 m below the flange, turned half a turn about the flange's Z. -->
  <joint name="ft_sensor_mount" type="fixed">
    <parent link="link_6"/><child link="ft_sensor"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="link_6"/><child link="tool"/>
    <origin xyz="-0.2 0 -0.08" rpy="0 0 3.14159265358979"/>
  </joint>
</robot>
