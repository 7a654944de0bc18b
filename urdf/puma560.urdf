<?xml version="1.0"?>
<!-- PUMA560, standard DH parameters of Corke's Robotics Toolbox (d1 = 0): a = 0, 0.4318, 0.0203, 0, 0, 0 m; d = 0, 0, 0.15005, 0.4318, 0, 0 m; alpha = pi/2, 0, -pi/2, pi/2, -pi/2, 0. base_link is DH frame 0, tool0 is DH frame 6. Joint i turns about z of DH frame i-1; joint i+1 sits at Tz(d_i) Tx(a_i) Rx(alpha_i) from it. Limits from the same toolbox (degrees: +-160, -45..225, -225..45, -110..170, +-100, +-266). -->
<robot name="puma560">
  <link name="base_link"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3"/>
  <link name="link4"/>
  <link name="link5"/>
  <link name="link6"/>
  <link name="tool0"/>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803191" upper="2.792526803191" effort="100" velocity="3"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785398163397" upper="3.926990816987" effort="100" velocity="3"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4318 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.926990816987" upper="0.785398163397" effort="100" velocity="3"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.919862177194" upper="2.96705972839" effort="100" velocity="3"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.745329251994" upper="1.745329251994" effort="100" velocity="3"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.642575810305" upper="4.642575810305" effort="100" velocity="3"/>
  </joint>
  <joint name="tool0_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
