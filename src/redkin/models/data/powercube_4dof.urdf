<?xml version="1.0"?>
<robot name="powercube_4dof">
  <link name="base_link"/>
  <link name="arm_1_link">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 0.0 0.0"/>
      <mass value="5.9907"/>
      <inertia ixx="0.0486744375" ixy="0.0" ixz="0.0" iyy="0.0486744375" iyz="0.0" izz="0.007488375000000002"/>
    </inertial>
  </link>
  <joint name="arm_1_joint" type="revolute">
    <parent link="base_link"/>
    <child link="arm_1_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.1415" upper="3.1415" velocity="2.0" effort="370.0"/>
  </joint>
  <link name="arm_2_link">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 0.0 0.0"/>
      <mass value="9.949607"/>
      <inertia ixx="0.08084055687500001" ixy="0.0" ixz="0.0" iyy="0.08084055687500001" iyz="0.0" izz="0.012437008750000002"/>
    </inertial>
  </link>
  <joint name="arm_2_joint" type="revolute">
    <parent link="arm_1_link"/>
    <child link="arm_2_link"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.97" upper="1.97" velocity="2.0" effort="370.0"/>
  </joint>
  <link name="arm_3_link">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 0.0 0.0"/>
      <mass value="5.983091"/>
      <inertia ixx="0.048612614375" ixy="0.0" ixz="0.0" iyy="0.048612614375" iyz="0.0" izz="0.007478863750000001"/>
    </inertial>
  </link>
  <joint name="arm_3_joint" type="revolute">
    <parent link="arm_2_link"/>
    <child link="arm_3_link"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.97" upper="1.97" velocity="2.0" effort="176.0"/>
  </joint>
  <link name="arm_4_link">
    <inertial>
      <origin xyz="0.0 0.0 0.1" rpy="0.0 0.0 0.0"/>
      <mass value="3.1780540000000004"/>
      <inertia ixx="0.012579797083333337" ixy="0.0" ixz="0.0" iyy="0.012579797083333337" iyz="0.0" izz="0.003972567500000001"/>
    </inertial>
  </link>
  <joint name="arm_4_joint" type="revolute">
    <parent link="arm_3_link"/>
    <child link="arm_4_link"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.97" upper="1.97" velocity="2.0" effort="20.1"/>
  </joint>
  <link name="tool0"/>
  <joint name="tool0_joint" type="fixed">
    <parent link="arm_4_link"/>
    <child link="tool0"/>
    <origin xyz="0.0 0.0 0.2" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
