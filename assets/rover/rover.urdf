<?xml version="1.0"?>
<!-- Four-wheel rocker rover test bed of Ishigami et al. (paper section 3.1), see README.md.
     SI units (m, kg, rad). Base frame: x forward, y left, z up; origin at the chassis box
     centre, which is NOMINAL_BASE_HEIGHT_M = 0.34 m above flat ground when all wheel centres
     are at z = 0.09 m. Wheels have no collision element on purpose: the terramechanics module
     supplies every wheel force. Generated numbers: inertias are exact box/cylinder formulas. -->
<robot name="rover">
  <material name="chassis"><color rgba="0.85 0.85 0.82 1"/></material>
  <material name="rocker"><color rgba="0.35 0.37 0.40 1"/></material>
  <material name="steer"><color rgba="0.55 0.57 0.60 1"/></material>
  <material name="wheel"><color rgba="0.75 0.76 0.78 1"/></material>
  <material name="marking"><color rgba="0.08 0.08 0.08 1"/></material>
  <material name="accent"><color rgba="0.80 0.45 0.10 1"/></material>

  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="22"/>
      <inertia ixx="0.24933333" ixy="0" ixz="0" iyy="0.39893333" iyz="0" izz="0.43706667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.4 0.28 0.24"/></geometry>
      <material name="chassis"/>
    </visual>
    <visual name="front_marker">
      <origin xyz="0.19 0 0.09" rpy="0 0 0"/>
      <geometry><box size="0.02 0.1 0.04"/></geometry>
      <material name="accent"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.4 0.28 0.24"/></geometry>
    </collision>
  </link>

  <link name="left_rocker">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0003125" ixy="0" ixz="0" iyy="0.029" iyz="0" izz="0.0289125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.48 0.03 0.04"/></geometry>
      <material name="rocker"/>
    </visual>
    <visual>
      <origin xyz="0 -0.035 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.015" length="0.07"/></geometry>
      <material name="rocker"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.48 0.03 0.04"/></geometry>
    </collision>
  </link>
  <joint name="left_rocker_joint" type="revolute">
    <parent link="body"/>
    <child link="left_rocker"/>
    <origin xyz="0 0.21 -0.09" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="0" velocity="10"/>
    <dynamics damping="1.0" friction="0"/>
  </joint>

  <link name="front_left_steer">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0029" ixy="0" ixz="0" iyy="0.0029" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.03"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.065 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.05 0.01 0.12"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.085 -0.16" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.025" length="0.03"/></geometry>
      <material name="steer"/>
    </visual>
  </link>
  <joint name="front_left_steer_joint" type="revolute">
    <parent link="left_rocker"/>
    <child link="front_left_steer"/>
    <origin xyz="0.22 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963" upper="1.5707963" effort="15.0" velocity="1.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="front_left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0030333333" ixy="0" ixz="0" iyy="0.00405" iyz="0" izz="0.0030333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.09" length="0.11"/></geometry>
      <material name="wheel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.16 0.114 0.02"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.084" rpy="0 0 0"/>
      <geometry><box size="0.02 0.112 0.012"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.084" rpy="0 0 0"/>
      <geometry><box size="0.02 0.112 0.012"/></geometry>
      <material name="marking"/>
    </visual>
  </link>
  <joint name="front_left_wheel_joint" type="continuous">
    <parent link="front_left_steer"/>
    <child link="front_left_wheel"/>
    <origin xyz="0 0 -0.16" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0"/>
  </joint>

  <link name="rear_left_steer">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0029" ixy="0" ixz="0" iyy="0.0029" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.03"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.065 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.05 0.01 0.12"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.085 -0.16" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.025" length="0.03"/></geometry>
      <material name="steer"/>
    </visual>
  </link>
  <joint name="rear_left_steer_joint" type="revolute">
    <parent link="left_rocker"/>
    <child link="rear_left_steer"/>
    <origin xyz="-0.22 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963" upper="1.5707963" effort="15.0" velocity="1.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="rear_left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0030333333" ixy="0" ixz="0" iyy="0.00405" iyz="0" izz="0.0030333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.09" length="0.11"/></geometry>
      <material name="wheel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.16 0.114 0.02"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.084" rpy="0 0 0"/>
      <geometry><box size="0.02 0.112 0.012"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.084" rpy="0 0 0"/>
      <geometry><box size="0.02 0.112 0.012"/></geometry>
      <material name="marking"/>
    </visual>
  </link>
  <joint name="rear_left_wheel_joint" type="continuous">
    <parent link="rear_left_steer"/>
    <child link="rear_left_wheel"/>
    <origin xyz="0 0 -0.16" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0"/>
  </joint>

  <link name="right_rocker">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0003125" ixy="0" ixz="0" iyy="0.029" iyz="0" izz="0.0289125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.48 0.03 0.04"/></geometry>
      <material name="rocker"/>
    </visual>
    <visual>
      <origin xyz="0 0.035 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.015" length="0.07"/></geometry>
      <material name="rocker"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.48 0.03 0.04"/></geometry>
    </collision>
  </link>
  <joint name="right_rocker_joint" type="revolute">
    <parent link="body"/>
    <child link="right_rocker"/>
    <origin xyz="0 -0.21 -0.09" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="0" velocity="10"/>
    <dynamics damping="1.0" friction="0"/>
  </joint>

  <link name="front_right_steer">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0029" ixy="0" ixz="0" iyy="0.0029" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.03"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 0.065 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.05 0.01 0.12"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 0.085 -0.16" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.025" length="0.03"/></geometry>
      <material name="steer"/>
    </visual>
  </link>
  <joint name="front_right_steer_joint" type="revolute">
    <parent link="right_rocker"/>
    <child link="front_right_steer"/>
    <origin xyz="0.22 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963" upper="1.5707963" effort="15.0" velocity="1.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="front_right_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0030333333" ixy="0" ixz="0" iyy="0.00405" iyz="0" izz="0.0030333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.09" length="0.11"/></geometry>
      <material name="wheel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.16 0.114 0.02"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.084" rpy="0 0 0"/>
      <geometry><box size="0.02 0.112 0.012"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.084" rpy="0 0 0"/>
      <geometry><box size="0.02 0.112 0.012"/></geometry>
      <material name="marking"/>
    </visual>
  </link>
  <joint name="front_right_wheel_joint" type="continuous">
    <parent link="front_right_steer"/>
    <child link="front_right_wheel"/>
    <origin xyz="0 0 -0.16" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0"/>
  </joint>

  <link name="rear_right_steer">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0029" ixy="0" ixz="0" iyy="0.0029" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.03"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 0.065 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.05 0.01 0.12"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 0.085 -0.16" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.025" length="0.03"/></geometry>
      <material name="steer"/>
    </visual>
  </link>
  <joint name="rear_right_steer_joint" type="revolute">
    <parent link="right_rocker"/>
    <child link="rear_right_steer"/>
    <origin xyz="-0.22 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963" upper="1.5707963" effort="15.0" velocity="1.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="rear_right_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0030333333" ixy="0" ixz="0" iyy="0.00405" iyz="0" izz="0.0030333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.09" length="0.11"/></geometry>
      <material name="wheel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.16 0.114 0.02"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.084" rpy="0 0 0"/>
      <geometry><box size="0.02 0.112 0.012"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.084" rpy="0 0 0"/>
      <geometry><box size="0.02 0.112 0.012"/></geometry>
      <material name="marking"/>
    </visual>
  </link>
  <joint name="rear_right_wheel_joint" type="continuous">
    <parent link="rear_right_steer"/>
    <child link="rear_right_wheel"/>
    <origin xyz="0 0 -0.16" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0"/>
  </joint>
</robot>
