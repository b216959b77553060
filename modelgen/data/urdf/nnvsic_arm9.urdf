<?xml version="1.0"?>
<!--
  nnvsic_arm9: the project's own 9-DOF redundant arm (a 7-DOF anthropomorphic z-y-z-y-z-y-z
  chain plus a second wrist pitch and a flange roll), one of the two arms of the dual-arm scene.

  Units SI (m, kg, kg m^2, N m, rad, rad/s). Every link frame sits on its joint axis; at q = 0
  the arm stands straight up along z of base_link and all frames are parallel to base_link.

  joint  axis  role            origin in parent (m)   limits (deg)
  joint1 z     base yaw        z = 0.10 (pedestal)    +-170
  joint2 y     shoulder pitch  z = 0.15               +-120
  joint3 z     upper-arm roll  z = 0.17               +-170
  joint4 y     elbow pitch     z = 0.17               +-150
  joint5 z     forearm roll    z = 0.15               +-170
  joint6 y     wrist pitch 1   z = 0.15               +-120
  joint7 z     wrist roll      z = 0.08               +-170
  joint8 y     wrist pitch 2   z = 0.08               +-120
  joint9 z     flange roll     z = 0.04               +-175
  tool_joint   fixed           z = 0.06 (flange, F/T sensor, pad)

  Upper arm 0.34 m, forearm 0.30 m, wrist 0.16 m, hand (joint8 to tool) 0.10 m; joint1 origin
  to tool point fully stretched: 1.05 m.

  Frame "tool" is the tool point T: the centre of the front face of the flat pad mounted on the
  F/T sensor, where the arm touches the object. Its z axis is the approach direction: out of the
  flange, into the object (the joint9 axis). At q = 0 its x and y axes are those of base_link.

  Inertias are those of solid cylinders of the visual size and the stated mass.
-->
<robot name="nnvsic_arm9">
  <material name="grey"><color rgba="0.65 0.65 0.65 1"/></material>
  <material name="blue"><color rgba="0.20 0.35 0.70 1"/></material>
  <material name="black"><color rgba="0.10 0.10 0.10 1"/></material>

  <!-- pedestal; joint1 sits on its top face -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="1.715000e-02" ixy="0" ixz="0" iyy="1.715000e-02" iyz="0" izz="2.430000e-02"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.09" length="0.1"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.09" length="0.1"/>
      </geometry>
    </collision>
  </link>

  <!-- joint1: base yaw -->
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="150" velocity="1.7"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="1.025937e-02" ixy="0" ixz="0" iyy="1.025937e-02" iyz="0" izz="7.393750e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.065" length="0.15"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.065" length="0.15"/>
      </geometry>
    </collision>
  </link>

  <!-- joint2: shoulder pitch -->
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="150" velocity="1.7"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="9.925000e-03" ixy="0" ixz="0" iyy="9.925000e-03" iyz="0" izz="5.400000e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.17"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.17"/>
      </geometry>
    </collision>
  </link>

  <!-- joint3: upper-arm roll -->
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.17" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="100" velocity="2"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="8.227917e-03" ixy="0" ixz="0" iyy="8.227917e-03" iyz="0" izz="3.932500e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.055" length="0.17"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.055" length="0.17"/>
      </geometry>
    </collision>
  </link>

  <!-- joint4: elbow pitch -->
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.17" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6180" upper="2.6180" effort="100" velocity="2"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="2.2"/>
      <inertia ixx="5.500000e-03" ixy="0" ixz="0" iyy="5.500000e-03" iyz="0" izz="2.750000e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.15"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.15"/>
      </geometry>
    </collision>
  </link>

  <!-- joint5: forearm roll -->
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="60" velocity="2.5"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="4.286250e-03" ixy="0" ixz="0" iyy="4.286250e-03" iyz="0" izz="1.822500e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.15"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.15"/>
      </geometry>
    </collision>
  </link>

  <!-- joint6: wrist pitch 1 -->
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="60" velocity="2.5"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="1.351458e-03" ixy="0" ixz="0" iyy="1.351458e-03" iyz="0" izz="1.316250e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.08"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.08"/>
      </geometry>
    </collision>
  </link>

  <!-- joint7: wrist roll -->
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="30" velocity="3"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="9.333333e-04" ixy="0" ixz="0" iyy="9.333333e-04" iyz="0" izz="8.000000e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.08"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.08"/>
      </geometry>
    </collision>
  </link>

  <!-- joint8: wrist pitch 2 -->
  <joint name="joint8" type="revolute">
    <parent link="link7"/>
    <child link="link8"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="30" velocity="3"/>
  </joint>
  <link name="link8">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="3.733333e-04" ixy="0" ixz="0" iyy="3.733333e-04" iyz="0" izz="5.600000e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.04"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.04"/>
      </geometry>
    </collision>
  </link>

  <!-- joint9: flange roll -->
  <joint name="joint9" type="revolute">
    <parent link="link8"/>
    <child link="link9"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543" upper="3.0543" effort="20" velocity="3"/>
  </joint>
  <link name="link9">
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="2.850000e-04" ixy="0" ixz="0" iyy="2.850000e-04" iyz="0" izz="3.675000e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.035" length="0.045"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.035" length="0.045"/>
      </geometry>
    </collision>
  </link>

  <!-- tool point T: front face of the pad; z = approach direction -->
  <joint name="tool_joint" type="fixed">
    <parent link="link9"/>
    <child link="tool"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 -0.0075" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="4.187500e-05" ixy="0" ixz="0" iyy="4.187500e-05" iyz="0" izz="8.000000e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0075" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.015"/>
      </geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0075" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.015"/>
      </geometry>
    </collision>
  </link>
</robot>
