<?xml version="1.0"?>
<robot name="lwa_like_7dof">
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
      <origin xyz="0.0 0.0 0.08645978177831545" rpy="0.0 0.0 0.0"/>
      <mass value="5.734939"/>
      <inertia ixx="0.017874454982910667" ixy="0.0" ixz="0.0" iyy="0.017874454982910667" iyz="0.0" izz="0.007168673750000001"/>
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
      <origin xyz="0.0 0.0 0.08645978177831545" rpy="0.0 0.0 0.0"/>
      <mass value="4.214668"/>
      <inertia ixx="0.008306210559881936" ixy="0.0" ixz="0.0" iyy="0.008306210559881936" iyz="0.0" izz="0.005268335000000001"/>
    </inertial>
  </link>
  <joint name="arm_3_joint" type="revolute">
    <parent link="arm_2_link"/>
    <child link="arm_3_link"/>
    <origin xyz="0.0 0.0 0.15" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.1415" upper="3.1415" velocity="2.0" effort="176.0"/>
  </joint>
  <link name="arm_4_link">
    <inertial>
      <origin xyz="0.0 0.0 0.09200475974709393" rpy="0.0 0.0 0.0"/>
      <mass value="3.669819"/>
      <inertia ixx="0.012648490909213142" ixy="0.0" ixz="0.0" iyy="0.012648490909213142" iyz="0.0" izz="0.004587273750000001"/>
    </inertial>
  </link>
  <joint name="arm_4_joint" type="revolute">
    <parent link="arm_3_link"/>
    <child link="arm_4_link"/>
    <origin xyz="0.0 0.0 0.15" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.97" upper="1.97" velocity="2.0" effort="176.0"/>
  </joint>
  <link name="arm_5_link">
    <inertial>
      <origin xyz="0.0 0.0 0.09200475974709393" rpy="0.0 0.0 0.0"/>
      <mass value="2.313272"/>
      <inertia ixx="0.004039318277334935" ixy="0.0" ixz="0.0" iyy="0.004039318277334935" iyz="0.0" izz="0.0028915900000000007"/>
    </inertial>
  </link>
  <joint name="arm_5_joint" type="revolute">
    <parent link="arm_4_link"/>
    <child link="arm_5_link"/>
    <origin xyz="0.0 0.0 0.15" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.1415" upper="3.1415" velocity="2.0" effort="41.6"/>
  </joint>
  <link name="arm_6_link">
    <inertial>
      <origin xyz="0.0 0.0 0.06475207784386294" rpy="0.0 0.0 0.0"/>
      <mass value="2.057856"/>
      <inertia ixx="0.004162241211460928" ixy="0.0" ixz="0.0" iyy="0.004162241211460928" iyz="0.0" izz="0.0025723200000000008"/>
    </inertial>
  </link>
  <joint name="arm_6_joint" type="revolute">
    <parent link="arm_5_link"/>
    <child link="arm_6_link"/>
    <origin xyz="0.0 0.0 0.15" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.97" upper="1.97" velocity="2.0" effort="20.1"/>
  </joint>
  <link name="arm_7_link">
    <inertial>
      <origin xyz="0.0 0.0 0.06475207784386294" rpy="0.0 0.0 0.0"/>
      <mass value="1.120198"/>
      <inertia ixx="0.0011640410622184476" ixy="0.0" ixz="0.0" iyy="0.0011640410622184476" iyz="0.0" izz="0.0014002475000000003"/>
    </inertial>
  </link>
  <joint name="arm_7_joint" type="revolute">
    <parent link="arm_6_link"/>
    <child link="arm_7_link"/>
    <origin xyz="0.0 0.0 0.1" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.1415" upper="3.1415" velocity="2.0" effort="9.6"/>
  </joint>
  <link name="tool0"/>
  <joint name="tool0_joint" type="fixed">
    <parent link="arm_7_link"/>
    <child link="tool0"/>
    <origin xyz="0.0 0.0 0.1" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
