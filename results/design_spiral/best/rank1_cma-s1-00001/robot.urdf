<?xml version="1.0"?>
<robot name="robot">
  <link name="world" />
  <joint name="mount" type="fixed">
    <parent link="world" />
    <child link="base_link" />
    <origin xyz="-0.028335079239774203 0.032027333469762727 0.14039864113328959" rpy="0.041499099680685825 0.22866035909571186 -0.91035726004830642" />
  </joint>
  <link name="base_link">
  </link>
  <link name="m1_yaw_proximal">
    <inertial>
      <origin xyz="0 0 0.11158" rpy="0 0 0" />
      <mass value="3.5870000000000002" />
      <inertia ixx="0.018114465262266666" ixy="0" ixz="0" iyy="0.018114465262266666" iyz="0" izz="0.0064565999999999998" />
    </inertial>
  </link>
  <joint name="m1_yaw_input" type="fixed">
    <parent link="base_link" />
    <child link="m1_yaw_proximal" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <link name="m1_yaw_distal">
    <inertial>
      <origin xyz="0 0 0.010919999999999999" rpy="0 0 0" />
      <mass value="0.56699999999999995" />
      <inertia ixx="0.00053283756959999996" ixy="0" ixz="0" iyy="0.00053283756959999996" iyz="0" izz="0.0010206" />
    </inertial>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="m1_yaw_proximal" />
    <child link="m1_yaw_distal" />
    <origin xyz="0 0 0.22316" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2.75" upper="2.75" velocity="2" effort="314" />
  </joint>
  <link name="m1_yaw_out">
  </link>
  <joint name="m1_yaw_output" type="fixed">
    <parent link="m1_yaw_distal" />
    <child link="m1_yaw_out" />
    <origin xyz="0 0 0.021839999999999998" rpy="0 0 0" />
  </joint>
  <link name="m2_link">
    <inertial>
      <origin xyz="0 0 0.10000000000000001" rpy="0 0 0" />
      <mass value="0.80000000000000004" />
      <inertia ixx="0.0033866666666666676" ixy="0" ixz="0" iyy="0.0033866666666666676" iyz="0" izz="0.0014400000000000001" />
    </inertial>
  </link>
  <joint name="m2_link_input" type="fixed">
    <parent link="m1_yaw_out" />
    <child link="m2_link" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <link name="m2_link_out">
  </link>
  <joint name="m2_link_output" type="fixed">
    <parent link="m2_link" />
    <child link="m2_link_out" />
    <origin xyz="0 0 0.20000000000000001" rpy="0 0 0" />
  </joint>
  <link name="m3_elbow_proximal">
    <inertial>
      <origin xyz="0 0.068330000000000002 0.043749999999999997" rpy="0 0 0" />
      <mass value="3.6139999999999999" />
      <inertia ixx="0.011182982586533332" ixy="0" ixz="0" iyy="0.0078652939272685074" iyz="-0.0021242335554344507" izz="0.0098228886592648234" />
    </inertial>
  </link>
  <joint name="m3_elbow_input" type="fixed">
    <parent link="m2_link_out" />
    <child link="m3_elbow_proximal" />
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966" />
  </joint>
  <link name="m3_elbow_distal">
    <inertial>
      <origin xyz="0 -0.043749999999999997 0.00975" rpy="0 0 0" />
      <mass value="1.1479999999999999" />
      <inertia ixx="0.0018020251666666664" ixy="0" ixz="0" iyy="0.0020538910059883031" iyz="-5.6130101334536133e-05" izz="0.001814534160678363" />
    </inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="m3_elbow_proximal" />
    <child link="m3_elbow_distal" />
    <origin xyz="0 0.13666 0.087499999999999994" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2.75" upper="2.75" velocity="2" effort="314" />
  </joint>
  <link name="m3_elbow_out">
  </link>
  <joint name="m3_elbow_output" type="fixed">
    <parent link="m3_elbow_distal" />
    <child link="m3_elbow_out" />
    <origin xyz="0 -0.087499999999999994 0.0195" rpy="-1.5707963267948966 0 3.1415926535897931" />
  </joint>
  <link name="m4_elbow_proximal">
    <inertial>
      <origin xyz="0 0.068330000000000002 0.043749999999999997" rpy="0 0 0" />
      <mass value="3.6139999999999999" />
      <inertia ixx="0.011182982586533332" ixy="0" ixz="0" iyy="0.0078652939272685074" iyz="-0.0021242335554344507" izz="0.0098228886592648234" />
    </inertial>
  </link>
  <joint name="m4_elbow_input" type="fixed">
    <parent link="m3_elbow_out" />
    <child link="m4_elbow_proximal" />
    <origin xyz="0 0 0" rpy="0 0 1.5707963267948966" />
  </joint>
  <link name="m4_elbow_distal">
    <inertial>
      <origin xyz="0 -0.043749999999999997 0.00975" rpy="0 0 0" />
      <mass value="1.1479999999999999" />
      <inertia ixx="0.0018020251666666664" ixy="0" ixz="0" iyy="0.0020538910059883031" iyz="-5.6130101334536133e-05" izz="0.001814534160678363" />
    </inertial>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="m4_elbow_proximal" />
    <child link="m4_elbow_distal" />
    <origin xyz="0 0.13666 0.087499999999999994" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2.75" upper="2.75" velocity="2" effort="314" />
  </joint>
  <link name="m4_elbow_out">
  </link>
  <joint name="m4_elbow_output" type="fixed">
    <parent link="m4_elbow_distal" />
    <child link="m4_elbow_out" />
    <origin xyz="0 -0.087499999999999994 0.0195" rpy="-1.5707963267948966 0 3.1415926535897931" />
  </joint>
  <link name="m5_elbow_proximal">
    <inertial>
      <origin xyz="0 0.068330000000000002 0.043749999999999997" rpy="0 0 0" />
      <mass value="3.6139999999999999" />
      <inertia ixx="0.011182982586533332" ixy="0" ixz="0" iyy="0.0078652939272685074" iyz="-0.0021242335554344507" izz="0.0098228886592648234" />
    </inertial>
  </link>
  <joint name="m5_elbow_input" type="fixed">
    <parent link="m4_elbow_out" />
    <child link="m5_elbow_proximal" />
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966" />
  </joint>
  <link name="m5_elbow_distal">
    <inertial>
      <origin xyz="0 -0.043749999999999997 0.00975" rpy="0 0 0" />
      <mass value="1.1479999999999999" />
      <inertia ixx="0.0018020251666666664" ixy="0" ixz="0" iyy="0.0020538910059883031" iyz="-5.6130101334536133e-05" izz="0.001814534160678363" />
    </inertial>
  </link>
  <joint name="joint_4" type="revolute">
    <parent link="m5_elbow_proximal" />
    <child link="m5_elbow_distal" />
    <origin xyz="0 0.13666 0.087499999999999994" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2.75" upper="2.75" velocity="2" effort="314" />
  </joint>
  <link name="m5_elbow_out">
  </link>
  <joint name="m5_elbow_output" type="fixed">
    <parent link="m5_elbow_distal" />
    <child link="m5_elbow_out" />
    <origin xyz="0 -0.087499999999999994 0.0195" rpy="-1.5707963267948966 0 3.1415926535897931" />
  </joint>
  <link name="m6_bend">
    <inertial>
      <origin xyz="-0.026749999999999999 0 0.087250000000000008" rpy="0 0 0" />
      <mass value="4.8600000000000003" />
      <inertia ixx="0.017082170582082553" ixy="0" ixz="0.0025551755079737345" iyy="0.017865562500000001" iyz="0" izz="0.0095313919179174471" />
    </inertial>
  </link>
  <joint name="m6_bend_input" type="fixed">
    <parent link="m5_elbow_out" />
    <child link="m6_bend" />
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966" />
  </joint>
  <link name="m6_bend_out">
  </link>
  <joint name="m6_bend_output" type="fixed">
    <parent link="m6_bend" />
    <child link="m6_bend_out" />
    <origin xyz="-0.053499999999999999 0 0.17450000000000002" rpy="0 -0.78539816339744828 0" />
  </joint>
  <link name="m7_elbow_proximal">
    <inertial>
      <origin xyz="0 0.068330000000000002 0.043749999999999997" rpy="0 0 0" />
      <mass value="3.6139999999999999" />
      <inertia ixx="0.011182982586533332" ixy="0" ixz="0" iyy="0.0078652939272685074" iyz="-0.0021242335554344507" izz="0.0098228886592648234" />
    </inertial>
  </link>
  <joint name="m7_elbow_input" type="fixed">
    <parent link="m6_bend_out" />
    <child link="m7_elbow_proximal" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <link name="m7_elbow_distal">
    <inertial>
      <origin xyz="0 -0.043749999999999997 0.00975" rpy="0 0 0" />
      <mass value="1.1479999999999999" />
      <inertia ixx="0.0018020251666666664" ixy="0" ixz="0" iyy="0.0020538910059883031" iyz="-5.6130101334536133e-05" izz="0.001814534160678363" />
    </inertial>
  </link>
  <joint name="joint_5" type="revolute">
    <parent link="m7_elbow_proximal" />
    <child link="m7_elbow_distal" />
    <origin xyz="0 0.13666 0.087499999999999994" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2.75" upper="2.75" velocity="2" effort="314" />
  </joint>
  <link name="m7_elbow_out">
  </link>
  <joint name="m7_elbow_output" type="fixed">
    <parent link="m7_elbow_distal" />
    <child link="m7_elbow_out" />
    <origin xyz="0 -0.087499999999999994 0.0195" rpy="-1.5707963267948966 0 3.1415926535897931" />
  </joint>
  <link name="m8_end_effector">
    <inertial>
      <origin xyz="0 0 0.094500000000000001" rpy="0 0 0" />
      <mass value="0.5" />
      <inertia ixx="0.0019383750000000002" ixy="0" ixz="0" iyy="0.0019383750000000002" iyz="0" izz="0.00089999999999999998" />
    </inertial>
  </link>
  <joint name="m8_end_effector_input" type="fixed">
    <parent link="m7_elbow_out" />
    <child link="m8_end_effector" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <link name="ee_link">
  </link>
  <joint name="m8_end_effector_output" type="fixed">
    <parent link="m8_end_effector" />
    <child link="ee_link" />
    <origin xyz="0 0 0.189" rpy="0 0 0" />
  </joint>
</robot>
