<?xml version="1.0"?>
<!-- Six-wheel rocker-bogie rover sized from NASA's Sojourner (Mars Pathfinder), see README.md.
     SI units (m, kg, rad). Base frame: x forward, y left, z up; origin at the chassis box
     centre, 0.2 m above flat ground when all wheel centres are at z = 0.065 m (zero sinkage).
     Wheels have no collision element on purpose: the terramechanics module supplies every
     wheel force. Inertias are exact box/cylinder formulas (README.md). -->
<robot name="rocker_bogie_6wheel">
  <material name="chassis"><color rgba="0.82 0.80 0.74 1"/></material>
  <material name="panel"><color rgba="0.12 0.16 0.30 1"/></material>
  <material name="rocker"><color rgba="0.35 0.37 0.40 1"/></material>
  <material name="steer"><color rgba="0.55 0.57 0.60 1"/></material>
  <material name="wheel"><color rgba="0.75 0.76 0.78 1"/></material>
  <material name="marking"><color rgba="0.08 0.08 0.08 1"/></material>
  <material name="accent"><color rgba="0.80 0.45 0.10 1"/></material>

  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.7"/>
      <inertia ixx="0.045783333" ixy="0" ixz="0" iyy="0.097373333" iyz="0" izz="0.12707667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.4 0.26 0.12"/></geometry>
      <material name="chassis"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.4 0.26 0.12"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><box size="0.44 0.3 0.01"/></geometry>
      <material name="panel"/>
    </visual>
    <visual>
      <origin xyz="0.20 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.02 0.1 0.04"/></geometry>
      <material name="accent"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.012" length="0.41"/></geometry>
      <material name="rocker"/>
    </visual>
  </link>

  <link name="left_rocker">
    <inertial>
      <origin xyz="0.015625 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="5.0833333e-05" ixy="0" ixz="0" iyy="0.0053633333" iyz="0" izz="0.0053541667"/>
    </inertial>
    <visual>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <geometry><box size="0.265 0.025 0.03"/></geometry>
      <material name="rocker"/>
    </visual>
    <collision>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <geometry><box size="0.265 0.025 0.03"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0625 0 -0.025" rpy="0 -0.3805064 0"/>
      <geometry><box size="0.134629 0.025 0.03"/></geometry>
      <material name="rocker"/>
    </visual>
  </link>
  <joint name="left_rocker_joint" type="revolute">
    <parent link="body"/>
    <child link="left_rocker"/>
    <origin xyz="0 0.205 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="0" velocity="10"/>
    <dynamics damping="1.0" friction="0"/>
  </joint>

  <link name="left_bogie">
    <inertial>
      <origin xyz="0.104167 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="3.8125e-05" ixy="0" ixz="0" iyy="0.001585" iyz="0" izz="0.001578125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.265 0.025 0.03"/></geometry>
      <material name="rocker"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.265 0.025 0.03"/></geometry>
    </collision>
  </link>
  <joint name="left_bogie_joint" type="revolute">
    <parent link="left_rocker"/>
    <child link="left_bogie"/>
    <origin xyz="-0.125 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6" upper="0.6" effort="0" velocity="10"/>
    <dynamics damping="1.0" friction="0"/>
  </joint>

  <link name="front_left_steer">
    <inertial>
      <origin xyz="0 0 -0.085" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00024166667" ixy="0" ixz="0" iyy="0.00024166667" iyz="0" izz="6.6666667e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.02"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.047 -0.085" rpy="0 0 0"/>
      <geometry><box size="0.035 0.008 0.1"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.057 -0.135" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.018" length="0.02"/></geometry>
      <material name="steer"/>
    </visual>
  </link>
  <joint name="front_left_steer_joint" type="revolute">
    <parent link="left_rocker"/>
    <child link="front_left_steer"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963" upper="1.5707963" effort="15.0" velocity="1.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="front_left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00058583333" ixy="0" ixz="0" iyy="0.000845" iyz="0" izz="0.00058583333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.065" length="0.07"/></geometry>
      <material name="wheel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.11 0.074 0.016"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
  </link>
  <joint name="front_left_wheel_joint" type="continuous">
    <parent link="front_left_steer"/>
    <child link="front_left_wheel"/>
    <origin xyz="0 0 -0.135" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0"/>
  </joint>

  <link name="middle_left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00058583333" ixy="0" ixz="0" iyy="0.000845" iyz="0" izz="0.00058583333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.065" length="0.07"/></geometry>
      <material name="wheel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.11 0.074 0.016"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
  </link>
  <joint name="middle_left_wheel_joint" type="continuous">
    <parent link="left_bogie"/>
    <child link="middle_left_wheel"/>
    <origin xyz="0.125 0 -0.085" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0"/>
  </joint>

  <link name="rear_left_steer">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="8.5416667e-05" ixy="0" ixz="0" iyy="8.5416667e-05" iyz="0" izz="6.6666667e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.02"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.047 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.035 0.008 0.05"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.057 -0.085" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.018" length="0.02"/></geometry>
      <material name="steer"/>
    </visual>
  </link>
  <joint name="rear_left_steer_joint" type="revolute">
    <parent link="left_bogie"/>
    <child link="rear_left_steer"/>
    <origin xyz="-0.125 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963" upper="1.5707963" effort="15.0" velocity="1.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="rear_left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00058583333" ixy="0" ixz="0" iyy="0.000845" iyz="0" izz="0.00058583333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.065" length="0.07"/></geometry>
      <material name="wheel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.11 0.074 0.016"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
  </link>
  <joint name="rear_left_wheel_joint" type="continuous">
    <parent link="rear_left_steer"/>
    <child link="rear_left_wheel"/>
    <origin xyz="0 0 -0.085" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0"/>
  </joint>

  <link name="right_rocker">
    <inertial>
      <origin xyz="0.015625 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="5.0833333e-05" ixy="0" ixz="0" iyy="0.0053633333" iyz="0" izz="0.0053541667"/>
    </inertial>
    <visual>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <geometry><box size="0.265 0.025 0.03"/></geometry>
      <material name="rocker"/>
    </visual>
    <collision>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <geometry><box size="0.265 0.025 0.03"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0625 0 -0.025" rpy="0 -0.3805064 0"/>
      <geometry><box size="0.134629 0.025 0.03"/></geometry>
      <material name="rocker"/>
    </visual>
  </link>
  <joint name="right_rocker_joint" type="revolute">
    <parent link="body"/>
    <child link="right_rocker"/>
    <origin xyz="0 -0.205 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="0" velocity="10"/>
    <dynamics damping="1.0" friction="0"/>
  </joint>

  <link name="right_bogie">
    <inertial>
      <origin xyz="0.104167 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="3.8125e-05" ixy="0" ixz="0" iyy="0.001585" iyz="0" izz="0.001578125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.265 0.025 0.03"/></geometry>
      <material name="rocker"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.265 0.025 0.03"/></geometry>
    </collision>
  </link>
  <joint name="right_bogie_joint" type="revolute">
    <parent link="right_rocker"/>
    <child link="right_bogie"/>
    <origin xyz="-0.125 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6" upper="0.6" effort="0" velocity="10"/>
    <dynamics damping="1.0" friction="0"/>
  </joint>

  <link name="front_right_steer">
    <inertial>
      <origin xyz="0 0 -0.085" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00024166667" ixy="0" ixz="0" iyy="0.00024166667" iyz="0" izz="6.6666667e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.02"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.047 -0.085" rpy="0 0 0"/>
      <geometry><box size="0.035 0.008 0.1"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.057 -0.135" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.018" length="0.02"/></geometry>
      <material name="steer"/>
    </visual>
  </link>
  <joint name="front_right_steer_joint" type="revolute">
    <parent link="right_rocker"/>
    <child link="front_right_steer"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963" upper="1.5707963" effort="15.0" velocity="1.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="front_right_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00058583333" ixy="0" ixz="0" iyy="0.000845" iyz="0" izz="0.00058583333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.065" length="0.07"/></geometry>
      <material name="wheel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.11 0.074 0.016"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
  </link>
  <joint name="front_right_wheel_joint" type="continuous">
    <parent link="front_right_steer"/>
    <child link="front_right_wheel"/>
    <origin xyz="0 0 -0.135" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0"/>
  </joint>

  <link name="middle_right_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00058583333" ixy="0" ixz="0" iyy="0.000845" iyz="0" izz="0.00058583333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.065" length="0.07"/></geometry>
      <material name="wheel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.11 0.074 0.016"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
  </link>
  <joint name="middle_right_wheel_joint" type="continuous">
    <parent link="right_bogie"/>
    <child link="middle_right_wheel"/>
    <origin xyz="0.125 0 -0.085" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0"/>
  </joint>

  <link name="rear_right_steer">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="8.5416667e-05" ixy="0" ixz="0" iyy="8.5416667e-05" iyz="0" izz="6.6666667e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.02"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.047 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.035 0.008 0.05"/></geometry>
      <material name="steer"/>
    </visual>
    <visual>
      <origin xyz="0 -0.057 -0.085" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.018" length="0.02"/></geometry>
      <material name="steer"/>
    </visual>
  </link>
  <joint name="rear_right_steer_joint" type="revolute">
    <parent link="right_bogie"/>
    <child link="rear_right_steer"/>
    <origin xyz="-0.125 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963" upper="1.5707963" effort="15.0" velocity="1.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="rear_right_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00058583333" ixy="0" ixz="0" iyy="0.000845" iyz="0" izz="0.00058583333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.065" length="0.07"/></geometry>
      <material name="wheel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.11 0.074 0.016"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.016 0.072 0.01"/></geometry>
      <material name="marking"/>
    </visual>
  </link>
  <joint name="rear_right_wheel_joint" type="continuous">
    <parent link="rear_right_steer"/>
    <child link="rear_right_wheel"/>
    <origin xyz="0 0 -0.085" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="3.0"/>
    <dynamics damping="0.0" friction="0"/>
  </joint>

</robot>
