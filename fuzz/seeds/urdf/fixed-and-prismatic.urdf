<robot name="mixed">
  <link name="world"/>
  <link name="carriage"><inertial><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="bracket"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool0"/>
  <joint name="slide" type="prismatic"><parent link="world"/><child link="carriage"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="200" velocity="0.5" acceleration="2"/></joint>
  <joint name="mount" type="fixed"><parent link="carriage"/><child link="bracket"/><origin xyz="0 0 0.3" rpy="0 0 1.57"/></joint>
  <joint name="spin" type="continuous"><parent link="bracket"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit effort="20" velocity="4"/></joint>
  <joint name="flange" type="fixed"><parent link="arm"/><child link="tool0"/><origin xyz="0.4 0 0"/></joint>
</robot>
