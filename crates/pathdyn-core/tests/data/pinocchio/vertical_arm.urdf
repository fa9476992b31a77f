<?xml version="1.0"?>
<robot name="vertical_arm">
  <link name="base"/>
  <link name="turret">
    <inertial><origin xyz="0 0 0"/><mass value="0"/>
      <inertia ixx="0.25" iyy="0.25" izz="0.5" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint0" type="continuous">
    <parent link="base"/><child link="turret"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0 0 0.25"/><mass value="10.0"/>
      <inertia ixx="0.20833333333333334" iyy="0.20833333333333334" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint1" type="continuous">
    <parent link="turret"/><child link="link1"/>
    <origin xyz="0 0 0.0"/><axis xyz="0 1 0"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0 0 0.25"/><mass value="6.0"/>
      <inertia ixx="0.125" iyy="0.125" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint2" type="continuous">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 1 0"/>
  </joint>
  <link name="tip"/>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/><child link="tip"/>
    <origin xyz="0 0 0.5"/>
  </joint>
</robot>
