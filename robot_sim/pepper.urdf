<?xml version="1.0"?>
<!-- A Pepper (SoftBank Robotics, v1.8) of primitive shapes, the project's own: 1.21 m tall,
     0.48 m wide, 0.425 m deep. Joint names and limits are NAOqi's. Only base_link collides
     (a 0.24 m-radius cylinder: the omnidirectional base); the rest is visual, so the head
     camera, the lasers and collision protection see the world, not the robot itself.
     Frame: x forward, y left, z up; base_link origin on the floor under the robot centre. -->
<robot name="pepper">
  <material name="white"><color rgba="0.93 0.93 0.93 1"/></material>
  <material name="grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="black"><color rgba="0.05 0.05 0.05 1"/></material>
  <material name="led"><color rgba="1 1 1 1"/></material>

  <link name="base_link">
    <inertial><mass value="13.0"/><origin xyz="0 0 0"/>
      <inertia ixx="0.4" ixy="0" ixz="0" iyy="0.4" iyz="0" izz="0.4"/></inertial>
    <visual><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.24" length="0.28"/></geometry>
      <material name="white"/></visual>
    <collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.24" length="0.28"/></geometry></collision>
  </link>

  <!-- Laser frames (Pepper: front, left, right at the base, about 10 cm high) -->
  <link name="SurroundingFrontLaser_frame"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="SurroundingFrontLaser_joint" type="fixed"><parent link="base_link"/>
    <child link="SurroundingFrontLaser_frame"/><origin xyz="0.25 0 0.10" rpy="0 0 0"/></joint>
  <link name="SurroundingLeftLaser_frame"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="SurroundingLeftLaser_joint" type="fixed"><parent link="base_link"/>
    <child link="SurroundingLeftLaser_frame"/><origin xyz="0 0.25 0.10" rpy="0 0 1.5708"/></joint>
  <link name="SurroundingRightLaser_frame"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="SurroundingRightLaser_joint" type="fixed"><parent link="base_link"/>
    <child link="SurroundingRightLaser_frame"/><origin xyz="0 -0.25 0.10" rpy="0 0 -1.5708"/></joint>

  <!-- Legs: KneePitch and HipPitch kept fixed (the sim does not bend Pepper) -->
  <link name="Tibia">
    <inertial><mass value="2.0"/><origin xyz="0 0 0.15"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
    <visual><origin xyz="0 0 0.16"/><geometry><cylinder radius="0.13" length="0.32"/></geometry>
      <material name="white"/></visual>
  </link>
  <joint name="KneePitch" type="fixed"><parent link="base_link"/><child link="Tibia"/>
    <origin xyz="0 0 0.27"/></joint>
  <link name="torso">
    <inertial><mass value="5.0"/><origin xyz="0 0 0.2"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
    <visual><origin xyz="0 0 0.19"/><geometry><box size="0.24 0.30 0.38"/></geometry>
      <material name="white"/></visual>
    <!-- the chest tablet -->
    <visual><origin xyz="0.125 0 0.17"/><geometry><box size="0.012 0.25 0.17"/></geometry>
      <material name="black"/></visual>
  </link>
  <joint name="HipPitch" type="fixed"><parent link="Tibia"/><child link="torso"/>
    <origin xyz="0 0 0.31"/></joint>

  <!-- Arms hang at the sides (fixed; the sim does not animate them) -->
  <link name="LArm"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><visual><origin xyz="0 0 -0.2"/><geometry><cylinder radius="0.045" length="0.42"/></geometry>
      <material name="white"/></visual></link>
  <joint name="LShoulderPitch" type="fixed"><parent link="torso"/><child link="LArm"/>
    <origin xyz="0 0.2 0.34"/></joint>
  <link name="RArm"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><visual><origin xyz="0 0 -0.2"/><geometry><cylinder radius="0.045" length="0.42"/></geometry>
      <material name="white"/></visual></link>
  <joint name="RShoulderPitch" type="fixed"><parent link="torso"/><child link="RArm"/>
    <origin xyz="0 -0.2 0.34"/></joint>

  <!-- Shoulder LEDs (Pepper's shoulder lights) -->
  <link name="LShoulderLed"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><visual><geometry><sphere radius="0.03"/></geometry><material name="led"/></visual></link>
  <joint name="LShoulderLed_joint" type="fixed"><parent link="torso"/><child link="LShoulderLed"/>
    <origin xyz="0 0.2 0.37"/></joint>
  <link name="RShoulderLed"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><visual><geometry><sphere radius="0.03"/></geometry><material name="led"/></visual></link>
  <joint name="RShoulderLed_joint" type="fixed"><parent link="torso"/><child link="RShoulderLed"/>
    <origin xyz="0 -0.2 0.37"/></joint>
  <link name="ChestLed"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><visual><geometry><box size="0.01 0.04 0.02"/></geometry><material name="led"/></visual></link>
  <joint name="ChestLed_joint" type="fixed"><parent link="torso"/><child link="ChestLed"/>
    <origin xyz="0.123 0 0.30"/></joint>

  <!-- Head: HeadYaw then HeadPitch, NAOqi limits and velocity limits -->
  <link name="Neck">
    <inertial><mass value="0.3"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0 -0.02"/><geometry><cylinder radius="0.05" length="0.06"/></geometry>
      <material name="grey"/></visual>
  </link>
  <joint name="HeadYaw" type="revolute"><parent link="torso"/><child link="Neck"/>
    <origin xyz="0 0 0.42"/><axis xyz="0 0 1"/>
    <limit lower="-2.0857" upper="2.0857" effort="2.0" velocity="7.17"/></joint>
  <link name="Head">
    <inertial><mass value="1.5"/><origin xyz="0 0 0.12"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0 0 0.10"/><geometry><sphere radius="0.11"/></geometry>
      <material name="white"/></visual>
  </link>
  <joint name="HeadPitch" type="revolute"><parent link="Neck"/><child link="Head"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.7068" upper="0.6371" effort="2.0" velocity="9.23"/></joint>

  <!-- Eyes = FaceLeds -->
  <link name="LEyeLed"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><visual><geometry><sphere radius="0.018"/></geometry><material name="led"/></visual></link>
  <joint name="LEyeLed_joint" type="fixed"><parent link="Head"/><child link="LEyeLed"/>
    <origin xyz="0.095 0.038 0.12"/></joint>
  <link name="REyeLed"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><visual><geometry><sphere radius="0.018"/></geometry><material name="led"/></visual></link>
  <joint name="REyeLed_joint" type="fixed"><parent link="Head"/><child link="REyeLed"/>
    <origin xyz="0.095 -0.038 0.12"/></joint>

  <!-- The 3D (depth) camera behind the eyes; optical axis = link x -->
  <link name="CameraDepth_frame"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="CameraDepth_joint" type="fixed"><parent link="Head"/><child link="CameraDepth_frame"/>
    <origin xyz="0.12 0 0.09"/></joint>
</robot>
