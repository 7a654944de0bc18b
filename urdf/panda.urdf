<?xml version="1.0"?>
<!--
  Franka Emika Panda (FER), kinematics only (no meshes, no inertia: empty links).

  Parameters: Franka's published modified (Craig) DH table of the Panda (Franka Control
  Interface documentation, https://frankaemika.github.io/docs/control_parameters.html,
  "Denavit-Hartenberg parameters"):
      joint  a (m)     d (m)   alpha
      1      0         0.333   0
      2      0         0       -pi/2
      3      0         0.316   pi/2
      4      0.0825    0       pi/2
      5      -0.0825   0.384   -pi/2
      6      0         0       pi/2
      7      0.088     0       pi/2
      flange 0         0.107   0
  with T(i-1, i) = Rx(alpha_i) Tx(a_i) Tz(d_i) Rz(q_i). Each joint's origin is that
  Rx(alpha) Tx(a) Tz(d) written as URDF xyz = (a, -d sin alpha, d cos alpha), rpy = (alpha, 0, 0),
  so panda_linkI is DH frame I (z along joint I's axis) and panda_link0 is DH frame 0.
  panda_link8 is the flange: DH frame 7 translated by 0.107 m along its z, same orientation.

  Frames and names match Franka's own description: franka_ros
  franka_description/robots/common/franka_arm.xacro (arm_id "panda", commit c11f000) and
  frankaemika/franka_description robots/fer/kinematics.yaml (commit b299b39) give the same
  xyz/rpy numbers for panda_joint1..panda_joint8 (the yaml writes pi/2 as 1.570796326794897): the
  DH table and their joint origins are the same transforms in two notations. Every link frame
  panda_link1..8 agrees with franka_ros's exactly and with the yaml's to 1.9e-15, at 1000
  configurations within the limits.

  Limits: Franka's datasheet (also franka_description robots/panda/joint_limits.yaml):
  position q1,q3,q5,q7 in [-2.8973, 2.8973], q2 in [-1.7628, 1.7628], q4 in [-3.0718, -0.0698],
  q6 in [-0.0175, 3.7525] rad; velocity 2.1750 rad/s (joints 1-4), 2.6100 rad/s (5-7);
  effort 87 N m (joints 1-4), 12 N m (5-7).

  Chain for taylorik: base panda_link0, tip panda_link8.
-->
<robot name="panda">
  <link name="panda_link0"/>
  <link name="panda_link1"/>
  <link name="panda_link2"/>
  <link name="panda_link3"/>
  <link name="panda_link4"/>
  <link name="panda_link5"/>
  <link name="panda_link6"/>
  <link name="panda_link7"/>
  <link name="panda_link8"/>
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.1750"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.1750"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.6100"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
</robot>
