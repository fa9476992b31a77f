<robot name="odd">
  <link name="base"/><link name="l1"/><link name="l2"/>
  <joint name="f" type="floating"><parent link="base"/><child link="l1"/></joint>
  <joint name="p" type="planar"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/></joint>
</robot>
