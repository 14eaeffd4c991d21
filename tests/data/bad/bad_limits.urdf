<?xml version="1.0"?>
<robot name="bad_limits">
  <link name="base"/>
  <link name="l1"/>
  <link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="1.0" upper="-1.0" velocity="0" effort="10"/>
  </joint>
  <joint name="jt" type="fixed">
    <parent link="l1"/><child link="tool"/><origin xyz="0.3 0 0"/>
  </joint>
</robot>
