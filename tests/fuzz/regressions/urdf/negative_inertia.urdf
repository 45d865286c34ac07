<?xml version="1.0"?>
<!--
  SAM: the DLR Suspended Aerial Manipulator, as samfov models it.
  world -> base_yaw (revolute z) -> platform -> lwr_mount (fixed) -> LWR4+ (7 revolute) -> flange
  -> tool (peg) -> tool_tip. Fixed frames: cam0_optical on the platform, cam1_optical on the flange.

  LWR4+ joint offsets, axes, limits, masses, COMs and inertias: CentroEPiaggio/kuka-lwr
  lwr_description (box/cylinder approximations, not identified values); see docs/architecture.md,
  Robot model.

  Platform assumptions (ours, not DLR's): the suspension point is 1.6 m above the floor, the platform
  is 0.8 x 0.8 x 0.2 m, 25 kg, with yaw inertia 4.0 kg m^2 (the paper's admittance uses
  M_adm = 7.2 kg m^2). The arm hangs 0.15 m off the yaw axis (on the side away from cam0) and 0.30 m below
  the platform origin, so a base yaw drags the arm base along a circle and the end effector feels
  it unless the controller keeps the yaw task in the arm's null space (on the axis, A1 would be
  coaxial with the yaw and no controller could show a difference).
  cam0 sits 0.40 m off the yaw axis and looks down and inward at the point 1.3 m below the platform
  on the yaw axis (about 0.3 m above the floor), so targets under the arm stay in view as it yaws.

  Collision convention: a <collision><cylinder radius="r" length="l"/> is read by samfov as a
  CAPSULE whose straight segment has length l along the local z axis, with hemispherical caps of
  radius r (urdfdom 3.0.1 rejects <capsule>). Total capsule length is l + 2r.
-->
<robot name="sam">
  <link name="world"/>

  <joint name="base_yaw" type="revolute">
    <parent link="world"/>
    <child link="platform"/>
    <origin xyz="0 0 1.6" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="200" velocity="1.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="platform">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="25.0"/>
      <inertia ixx="-5" ixy="0" ixz="0" iyy="2.2" iyz="0" izz="4.0"/>
    </inertial>
  </link>

  <joint name="lwr_mount" type="fixed">
    <parent link="platform"/>
    <child link="lwr_base"/>
    <origin xyz="-0.15 0 -0.30" rpy="3.14159265358979 0 0"/>
  </joint>
  <link name="lwr_base">
    <inertial>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0049" ixy="0" ixz="0" iyy="0.0049" iyz="0" izz="0.0049"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.0"/></geometry>
    </collision>
  </link>

  <joint name="a1" type="revolute">
    <parent link="lwr_base"/>
    <child link="lwr_link_1"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="176" velocity="1.91986"/>
  </joint>
  <link name="lwr_link_1">
    <inertial>
      <origin xyz="0 -0.06 0.130" rpy="0 0 0"/>
      <mass value="2.35"/>
      <inertia ixx="0.01606" ixy="0" ixz="0" iyy="0.00352" iyz="0" izz="0.01394"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.20"/></geometry>
    </collision>
  </link>

  <joint name="a2" type="revolute">
    <parent link="lwr_link_1"/>
    <child link="lwr_link_2"/>
    <origin xyz="0 0 0.2005" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="176" velocity="1.91986"/>
  </joint>
  <link name="lwr_link_2">
    <inertial>
      <origin xyz="0 0.06 0.07" rpy="0 0 0"/>
      <mass value="2.35"/>
      <inertia ixx="0.01606" ixy="0" ixz="0" iyy="0.00352" iyz="0" izz="0.01394"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.20"/></geometry>
    </collision>
  </link>

  <joint name="e1" type="revolute">
    <parent link="lwr_link_2"/>
    <child link="lwr_link_3"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="100" velocity="2.23402"/>
  </joint>
  <link name="lwr_link_3">
    <inertial>
      <origin xyz="0 0.06 0.130" rpy="0 0 0"/>
      <mass value="2.35"/>
      <inertia ixx="0.01606" ixy="0" ixz="0" iyy="0.00352" iyz="0" izz="0.01394"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.20"/></geometry>
    </collision>
  </link>

  <joint name="a3" type="revolute">
    <parent link="lwr_link_3"/>
    <child link="lwr_link_4"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="100" velocity="2.23402"/>
  </joint>
  <link name="lwr_link_4">
    <inertial>
      <origin xyz="0 -0.06 0.07" rpy="0 0 0"/>
      <mass value="2.35"/>
      <inertia ixx="0.01606" ixy="0" ixz="0" iyy="0.00352" iyz="0" izz="0.01394"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.20"/></geometry>
    </collision>
  </link>

  <joint name="a4" type="revolute">
    <parent link="lwr_link_4"/>
    <child link="lwr_link_5"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="100" velocity="3.56047"/>
  </joint>
  <link name="lwr_link_5">
    <inertial>
      <origin xyz="0 0 0.124" rpy="0 0 0"/>
      <mass value="2.35"/>
      <inertia ixx="0.01486" ixy="0" ixz="0" iyy="0.00352" iyz="0" izz="0.01275"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.19"/></geometry>
    </collision>
  </link>

  <joint name="a5" type="revolute">
    <parent link="lwr_link_5"/>
    <child link="lwr_link_6"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="38" velocity="3.21141"/>
  </joint>
  <link name="lwr_link_6">
    <inertial>
      <origin xyz="0 0 0.0625" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.00286" ixy="0" ixz="0" iyy="0.00286" iyz="0" izz="0.00286"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.039" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.078"/></geometry>
    </collision>
  </link>

  <joint name="a6" type="revolute">
    <parent link="lwr_link_6"/>
    <child link="lwr_link_7"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="38" velocity="3.21141"/>
  </joint>
  <link name="lwr_link_7">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.000417" ixy="0" ixz="0" iyy="0.000417" iyz="0" izz="0.000417"/>
    </inertial>
  </link>

  <!-- The flange is at A6's origin. -->
  <joint name="lwr_flange_joint" type="fixed">
    <parent link="lwr_link_7"/>
    <child link="lwr_flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="lwr_flange"/>

  <!-- Peg: aluminium cylinder, 0.12 m long, 25 mm diameter (0.159 kg). -->
  <joint name="tool_joint" type="fixed">
    <parent link="lwr_flange"/>
    <child link="tool"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="0.159"/>
      <inertia ixx="0.000197" ixy="0" ixz="0" iyy="0.000197" iyz="0" izz="0.0000124"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0125" length="0.095"/></geometry>
    </collision>
  </link>
  <joint name="tool_tip_joint" type="fixed">
    <parent link="tool"/>
    <child link="tool_tip"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
  <link name="tool_tip"/>

  <!-- cam1: hand-eye camera beside the peg, looking along the tool, tilted 10 deg towards it. -->
  <joint name="cam1_joint" type="fixed">
    <parent link="lwr_flange"/>
    <child link="cam1_optical"/>
    <origin xyz="0.06 0 0.02" rpy="0 -0.174533 0"/>
  </joint>
  <link name="cam1_optical">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="0.00002" ixy="0" ixz="0" iyy="0.00002" iyz="0" izz="0.00002"/>
    </inertial>
  </link>

  <!-- cam0: eye-to-hand camera on the platform (optical frame: x right, y down, z forward). -->
  <joint name="cam0_joint" type="fixed">
    <parent link="platform"/>
    <child link="cam0_optical"/>
    <origin xyz="0.40 0 -0.05" rpy="-2.83188970904734 0 1.5707963267949"/>
  </joint>
  <link name="cam0_optical">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
</robot>
