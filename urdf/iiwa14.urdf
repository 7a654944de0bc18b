<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820, kinematics only (no meshes, no inertia: empty links).

  Parameters: standard DH from the iiwa 14 R820 dimensions in KUKA's specification (link lengths
  0.36, 0.42, 0.40, 0.126 m between the mounting flange, the shoulder (A2), elbow (A4),
  wrist (A6) and the media flange):
      joint  a (m)  d (m)   alpha
      1      0      0.36    -pi/2
      2      0      0       pi/2
      3      0      0.42    pi/2
      4      0      0       -pi/2
      5      0      0.40    -pi/2
      6      0      0       pi/2
      7      0      0.126   0
  with T(i-1, i) = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i). Joint i turns about z of DH frame i-1;
  joint i+1 sits at Tz(d_i) Tx(a_i) Rx(alpha_i) from it, written as URDF xyz = (a_i, 0, d_i),
  rpy = (alpha_i, 0, 0). Frames:
    iiwa_link_0   DH frame 0 = the mounting flange (base), z up;
    iiwa_link_i   DH frame i-1 turned by q_i about its z (i = 1..7): z along joint i's axis;
    iiwa_link_ee  DH frame 7 = the media flange (tip).
  At q = 0 the arm points straight up, the joint axes are +z, +y, +z, -y, +z, +y, +z of the base
  and the tip is at (0, 0, 1.306) with the base's orientation. The names are those of
  IFL-CAMP/iiwa_stack (robot_name "iiwa"), whose iiwa_link_0 and iiwa_link_ee are these frames;
  its intermediate link frames sit elsewhere along the links (at its mesh origins).

  Checked against public descriptions (same q, 1000 configurations within the limits): joint
  axes and their signs agree with IFL-CAMP/iiwa_stack iiwa14.xacro (media flange iiwa_link_ee
  equal to 1e-15), bullet3 data/kuka_iiwa/model.urdf (link_7 + 0.045 m, equal to 2.4e-11: it
  rounds pi to 12 digits) and ros-industrial/kuka_experimental lbr_iiwa_14_r820.urdf (tool0;
  the same axes, but its joint_a2 origin has x = -0.00043624 m, undone at joint_a4, which moves
  the axes of joints 2 and 3 by 0.436 mm and tool0 by up to 0.86 mm away from q = 0).

  Limits: KUKA LBR iiwa 14 R820 datasheet: position +-170, +-120, +-170, +-120, +-170, +-120,
  +-175 deg; velocity 85, 85, 100, 75, 130, 135, 135 deg/s; torque 320, 320, 176, 176, 110,
  40, 40 N m (KUKA LBR iiwa brochure, axis data table). Given here in rad and rad/s as the
  nearest doubles (shortest round-trip decimals of deg * pi / 180).

  Chain for taylorik: base iiwa_link_0, tip iiwa_link_ee.
-->
<robot name="iiwa14">
  <link name="iiwa_link_0"/>
  <link name="iiwa_link_1"/>
  <link name="iiwa_link_2"/>
  <link name="iiwa_link_3"/>
  <link name="iiwa_link_4"/>
  <link name="iiwa_link_5"/>
  <link name="iiwa_link_6"/>
  <link name="iiwa_link_7"/>
  <link name="iiwa_link_ee"/>
  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="320" velocity="1.4835298641951802"/>
  </joint>
  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.36" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="320" velocity="1.4835298641951802"/>
  </joint>
  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.7453292519943295"/>
  </joint>
  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.42" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.3089969389957472"/>
  </joint>
  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.2689280275926285"/>
  </joint>
  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0 0.4" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="2.356194490192345"/>
  </joint>
  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40" velocity="2.356194490192345"/>
  </joint>
  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee"/>
    <origin xyz="0 0 0.126" rpy="0 0 0"/>
  </joint>
</robot>
