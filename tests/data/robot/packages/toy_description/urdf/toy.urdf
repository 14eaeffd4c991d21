<?xml version="1.0"?>
<!-- Test arm: a continuous joint, a revolute joint with velocity 0 (use the
     default), a prismatic finger off the base-to-tool chain (locked). -->
<robot name="toy">
  <link name="base_link"/>
  <link name="link1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="link2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="finger"><inertial><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="tool"/>
  <joint name="spin" type="continuous">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="10" velocity="1.5"/>
  </joint>
  <joint name="bend" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.3" rpy="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit effort="10" lower="-1" upper="1" velocity="0"/>
  </joint>
  <joint name="finger_joint" type="prismatic">
    <parent link="link1"/><child link="finger"/>
    <origin xyz="0.05 0 0.1" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit effort="10" lower="0" upper="0.04" velocity="0.2"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link2"/><child link="tool"/>
    <origin xyz="0.1 0 0.25" rpy="0 0.2 0"/>
  </joint>
</robot>
