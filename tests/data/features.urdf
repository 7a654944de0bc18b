<?xml version="1.0"?>
<!-- A test arm using the URDF features real description packages use: root link
     inertia, fixed joints, rpy origins, continuous and prismatic joints, a
     non-axis-aligned axis, meshes that are referenced but absent, side branches
     with a mimic joint and a floating joint. -->
<robot name="features">
  <link name="world"/>
  <joint name="world_joint" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0.5 -0.25 0" rpy="0 0 0.7"/>
  </joint>
  <link name="base_link">
    <inertial>
      <mass value="4.0"/>
      <origin xyz="0 0 0.05"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <visual><geometry><mesh filename="package://missing_description/meshes/base.dae"/></geometry></visual>
  </link>
  <link name="mount"/>
  <link name="l1"/>
  <link name="l2">
    <visual><geometry><mesh filename="package://missing_description/meshes/l2.stl" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><geometry><mesh filename="file:///nonexistent/l2_collision.stl"/></geometry></collision>
  </link>
  <link name="l3"/>
  <link name="l4"/>
  <link name="tool0"/>
  <link name="finger"/>
  <link name="camera"/>
  <link name="free_body"/>
  <joint name="mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="mount"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.1 -0.2 0.3"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="mount"/>
    <child link="l1"/>
    <origin xyz="0 0 0.4" rpy="0 0.5 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.3 0 0" rpy="0.2 0 0.1"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0 0.1 0.2" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" effort="10" velocity="1"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="l3"/>
    <child link="l4"/>
    <origin xyz="0.2 0 0" rpy="-0.3 0.4 0.5"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="l4"/>
    <child link="tool0"/>
    <origin xyz="0.05 0 0.1" rpy="0 0 1.0"/>
  </joint>
  <joint name="finger_joint" type="revolute">
    <parent link="l4"/>
    <child link="finger"/>
    <origin xyz="0 0.02 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="j4" multiplier="2" offset="0"/>
  </joint>
  <joint name="camera_joint" type="fixed">
    <parent link="base_link"/>
    <child link="camera"/>
    <origin xyz="0 0 1"/>
  </joint>
  <joint name="free_joint" type="floating">
    <parent link="world"/>
    <child link="free_body"/>
  </joint>
</robot>
