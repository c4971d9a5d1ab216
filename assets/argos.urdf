<?xml version="1.0"?>
<!-- Argos, the 53 kg vineyard-inspection quadruped of the thesis (Tables 2-1, 2-2, 2-3, Appendices D and F).
     Frames: x forward, y left, z up (REP-103). The trunk frame sits at the body CoM.
     Every value the thesis does not give (link CoMs, link inertias, knee offset, joint limits) is
     explained in docs/robot.md. This file is the single source of truth for the robot. -->
<robot name="argos">
  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="25.0"/>
      <inertia ixx="0.26" ixy="0" ixz="0" iyy="1.07" iyz="0" izz="1.05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.8 0.26 0.2"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.8 0.26 0.2"/></geometry>
    </collision>
  </link>

  <!-- FL -->
  <joint name="FL_abad_joint" type="revolute">
    <parent link="trunk"/>
    <child link="FL_abad"/>
    <origin xyz="0.43 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6109" upper="0.6109" effort="120" velocity="15"/>
  </joint>
  <link name="FL_abad">
    <inertial>
      <origin xyz="0 0.178 0" rpy="0 0 0"/>
      <mass value="2.34"/>
      <inertia ixx="0.0115001" ixy="0" ixz="0" iyy="0.00236925" iyz="0" izz="0.0115001"/>
    </inertial>
    <visual>
      <origin xyz="0 0.115 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.23"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.115 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.23"/></geometry>
    </collision>
  </link>
  <joint name="FL_hip_joint" type="revolute">
    <parent link="FL_abad"/>
    <child link="FL_thigh"/>
    <origin xyz="0 0.23 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.7453" upper="1.0472" effort="120" velocity="15"/>
  </joint>
  <link name="FL_thigh">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="2.91"/>
      <inertia ixx="0.0500717" ixy="0" ixz="0" iyy="0.0500717" iyz="0" izz="0.00178238"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.22517" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.45034"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.22517" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.45034"/></geometry>
    </collision>
  </link>
  <joint name="FL_knee_joint" type="revolute">
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <origin xyz="0 0 -0.45034" rpy="0 0.21581 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.25" upper="2.6" effort="120" velocity="15"/>
  </joint>
  <link name="FL_calf">
    <inertial>
      <origin xyz="0 0 -0.126" rpy="0 0 0"/>
      <mass value="1.74"/>
      <inertia ixx="0.0555846" ixy="0" ixz="0" iyy="0.0555846" iyz="0" izz="0.00054375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.308815" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.61763"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.308815" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.61763"/></geometry>
    </collision>
  </link>
  <joint name="FL_foot_joint" type="fixed">
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
    <origin xyz="0 0 -0.61763" rpy="0 0 0"/>
  </joint>
  <link name="FL_foot">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>

  <!-- FR -->
  <joint name="FR_abad_joint" type="revolute">
    <parent link="trunk"/>
    <child link="FR_abad"/>
    <origin xyz="0.43 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.6109" upper="0.6109" effort="120" velocity="15"/>
  </joint>
  <link name="FR_abad">
    <inertial>
      <origin xyz="0 -0.178 0" rpy="0 0 0"/>
      <mass value="2.34"/>
      <inertia ixx="0.0115001" ixy="0" ixz="0" iyy="0.00236925" iyz="0" izz="0.0115001"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.115 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.23"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.115 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.23"/></geometry>
    </collision>
  </link>
  <joint name="FR_hip_joint" type="revolute">
    <parent link="FR_abad"/>
    <child link="FR_thigh"/>
    <origin xyz="0 -0.23 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.7453" upper="1.0472" effort="120" velocity="15"/>
  </joint>
  <link name="FR_thigh">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="2.91"/>
      <inertia ixx="0.0500717" ixy="0" ixz="0" iyy="0.0500717" iyz="0" izz="0.00178238"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.22517" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.45034"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.22517" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.45034"/></geometry>
    </collision>
  </link>
  <joint name="FR_knee_joint" type="revolute">
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <origin xyz="0 0 -0.45034" rpy="0 0.21581 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.25" upper="2.6" effort="120" velocity="15"/>
  </joint>
  <link name="FR_calf">
    <inertial>
      <origin xyz="0 0 -0.126" rpy="0 0 0"/>
      <mass value="1.74"/>
      <inertia ixx="0.0555846" ixy="0" ixz="0" iyy="0.0555846" iyz="0" izz="0.00054375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.308815" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.61763"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.308815" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.61763"/></geometry>
    </collision>
  </link>
  <joint name="FR_foot_joint" type="fixed">
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
    <origin xyz="0 0 -0.61763" rpy="0 0 0"/>
  </joint>
  <link name="FR_foot">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>

  <!-- RL -->
  <joint name="RL_abad_joint" type="revolute">
    <parent link="trunk"/>
    <child link="RL_abad"/>
    <origin xyz="-0.43 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6109" upper="0.6109" effort="120" velocity="15"/>
  </joint>
  <link name="RL_abad">
    <inertial>
      <origin xyz="0 0.178 0" rpy="0 0 0"/>
      <mass value="2.34"/>
      <inertia ixx="0.0115001" ixy="0" ixz="0" iyy="0.00236925" iyz="0" izz="0.0115001"/>
    </inertial>
    <visual>
      <origin xyz="0 0.115 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.23"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.115 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.23"/></geometry>
    </collision>
  </link>
  <joint name="RL_hip_joint" type="revolute">
    <parent link="RL_abad"/>
    <child link="RL_thigh"/>
    <origin xyz="0 0.23 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.7453" upper="1.0472" effort="120" velocity="15"/>
  </joint>
  <link name="RL_thigh">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="2.91"/>
      <inertia ixx="0.0500717" ixy="0" ixz="0" iyy="0.0500717" iyz="0" izz="0.00178238"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.22517" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.45034"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.22517" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.45034"/></geometry>
    </collision>
  </link>
  <joint name="RL_knee_joint" type="revolute">
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <origin xyz="0 0 -0.45034" rpy="0 0.21581 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.25" upper="2.6" effort="120" velocity="15"/>
  </joint>
  <link name="RL_calf">
    <inertial>
      <origin xyz="0 0 -0.126" rpy="0 0 0"/>
      <mass value="1.74"/>
      <inertia ixx="0.0555846" ixy="0" ixz="0" iyy="0.0555846" iyz="0" izz="0.00054375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.308815" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.61763"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.308815" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.61763"/></geometry>
    </collision>
  </link>
  <joint name="RL_foot_joint" type="fixed">
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
    <origin xyz="0 0 -0.61763" rpy="0 0 0"/>
  </joint>
  <link name="RL_foot">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>

  <!-- RR -->
  <joint name="RR_abad_joint" type="revolute">
    <parent link="trunk"/>
    <child link="RR_abad"/>
    <origin xyz="-0.43 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.6109" upper="0.6109" effort="120" velocity="15"/>
  </joint>
  <link name="RR_abad">
    <inertial>
      <origin xyz="0 -0.178 0" rpy="0 0 0"/>
      <mass value="2.34"/>
      <inertia ixx="0.0115001" ixy="0" ixz="0" iyy="0.00236925" iyz="0" izz="0.0115001"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.115 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.23"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.115 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.23"/></geometry>
    </collision>
  </link>
  <joint name="RR_hip_joint" type="revolute">
    <parent link="RR_abad"/>
    <child link="RR_thigh"/>
    <origin xyz="0 -0.23 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.7453" upper="1.0472" effort="120" velocity="15"/>
  </joint>
  <link name="RR_thigh">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="2.91"/>
      <inertia ixx="0.0500717" ixy="0" ixz="0" iyy="0.0500717" iyz="0" izz="0.00178238"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.22517" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.45034"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.22517" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.45034"/></geometry>
    </collision>
  </link>
  <joint name="RR_knee_joint" type="revolute">
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <origin xyz="0 0 -0.45034" rpy="0 0.21581 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.25" upper="2.6" effort="120" velocity="15"/>
  </joint>
  <link name="RR_calf">
    <inertial>
      <origin xyz="0 0 -0.126" rpy="0 0 0"/>
      <mass value="1.74"/>
      <inertia ixx="0.0555846" ixy="0" ixz="0" iyy="0.0555846" iyz="0" izz="0.00054375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.308815" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.61763"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.308815" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.61763"/></geometry>
    </collision>
  </link>
  <joint name="RR_foot_joint" type="fixed">
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
    <origin xyz="0 0 -0.61763" rpy="0 0 0"/>
  </joint>
  <link name="RR_foot">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>
</robot>
