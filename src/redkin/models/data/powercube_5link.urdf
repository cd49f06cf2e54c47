<?xml version="1.0"?>
<robot name="powercube_5link">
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
      <mass value="7.166531999999999"/>
      <inertia ixx="0.0582280725" ixy="0.0" ixz="0.0" iyy="0.0582280725" iyz="0.0" izz="0.008958165"/>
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
      <origin xyz="0.0 0.0 0.125" rpy="0.0 0.0 0.0"/>
      <mass value="5.97211"/>
      <inertia ixx="0.03483730833333334" ixy="0.0" ixz="0.0" iyy="0.03483730833333334" iyz="0.0" izz="0.007465137500000002"/>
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
      <mass value="4.777688"/>
      <inertia ixx="0.01891168166666667" ixy="0.0" ixz="0.0" iyy="0.01891168166666667" iyz="0.0" izz="0.005972110000000002"/>
    </inertial>
  </link>
  <joint name="arm_4_joint" type="revolute">
    <parent link="arm_3_link"/>
    <child link="arm_4_link"/>
    <origin xyz="0.0 0.0 0.25" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.97" upper="1.97" velocity="2.0" effort="20.1"/>
  </joint>
  <link name="arm_5_link">
    <inertial>
      <origin xyz="0.0 0.0 0.075" rpy="0.0 0.0 0.0"/>
      <mass value="3.5832659999999996"/>
      <inertia ixx="0.008958164999999999" ixy="0.0" ixz="0.0" iyy="0.008958164999999999" iyz="0.0" izz="0.0044790825"/>
    </inertial>
  </link>
  <joint name="arm_5_joint" type="revolute">
    <parent link="arm_4_link"/>
    <child link="arm_5_link"/>
    <origin xyz="0.0 0.0 0.2" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.97" upper="1.97" velocity="2.0" effort="20.1"/>
  </joint>
  <link name="arm_6_link">
    <inertial>
      <origin xyz="0.0 0.0 0.05" rpy="0.0 0.0 0.0"/>
      <mass value="2.388844"/>
      <inertia ixx="0.0034837308333333337" ixy="0.0" ixz="0.0" iyy="0.0034837308333333337" iyz="0.0" izz="0.002986055000000001"/>
    </inertial>
  </link>
  <joint name="arm_6_joint" type="revolute">
    <parent link="arm_5_link"/>
    <child link="arm_6_link"/>
    <origin xyz="0.0 0.0 0.15" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.97" upper="1.97" velocity="2.0" effort="20.1"/>
  </joint>
  <link name="tool0"/>
  <joint name="tool0_joint" type="fixed">
    <parent link="arm_6_link"/>
    <child link="tool0"/>
    <origin xyz="0.0 0.0 0.1" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
