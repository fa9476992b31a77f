<robot name="bad">
  <link name="base"/>
  <link name="l1"><inertial><mass value="-1"/><inertia ixx="nan" ixy="0" ixz="0" iyy="-0.1" iyz="0" izz="1e400"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 0"/><limit effort="1" velocity="1" lower="0" upper="1"/></joint>
</robot>
