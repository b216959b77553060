<?xml version="1.0"?>
<!-- A test arm with every joint kind nnvsic supports: revolute about unaligned and negative
     axes, continuous, prismatic, and fixed joints between and after them. -->
<robot name="mixed_joints">
  <link name="base_link"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2b"/>
  <link name="l3"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l4"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l5"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l6"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="flange"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="l1"/>
    <origin xyz="0 0 0.2" rpy="0 0 0.3"/><axis xyz="0 0 -1"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.05 0 0.1" rpy="0.2 -0.1 0"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="j2_fixed" type="fixed">
    <parent link="l2"/><child link="l2b"/>
    <origin xyz="0 0.03 0.25" rpy="0 0.4 0"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="l2b"/><child link="l3"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-0.1" upper="0.2" effort="10" velocity="1"/>
  </joint>
  <joint name="j4" type="continuous">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0.1 0 0.1" rpy="0 0 0"/><axis xyz="1 0 0"/>
  </joint>
  <joint name="j5" type="prismatic">
    <parent link="l4"/><child link="l5"/>
    <origin xyz="0 0 0.1" rpy="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.1" effort="10" velocity="1"/>
  </joint>
  <joint name="j6" type="continuous">
    <parent link="l5"/><child link="l6"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/><axis xyz="0.267261 0.534522 0.801784"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="l6"/><child link="flange"/>
    <origin xyz="0.02 -0.01 0.12" rpy="0.1 0.2 0.3"/>
  </joint>
</robot>
