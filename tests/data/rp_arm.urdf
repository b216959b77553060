<?xml version="1.0"?>
<!-- A revolute-prismatic test arm: a turret (revolute about z), a shoulder (revolute about y)
     and a telescoping boom (prismatic along x, 0 to 0.5 m). Its reach from the turret axis is
     0.85 m, of which 0.5 m is the boom's travel. -->
<robot name="rp_arm">
  <link name="base_link"/>
  <link name="turret"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="shoulder"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="boom"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="flange"/>
  <joint name="turret_joint" type="revolute">
    <parent link="base_link"/><child link="turret"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="shoulder_joint" type="revolute">
    <parent link="turret"/><child link="shoulder"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="1"/>
  </joint>
  <joint name="boom_joint" type="prismatic">
    <parent link="shoulder"/><child link="boom"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" effort="10" velocity="1"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="boom"/><child link="flange"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
  </joint>
</robot>
