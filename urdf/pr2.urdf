<?xml version="1.0"?>
<!-- The project's own PR2: planar base, torso lift, right arm (7 joints), parallel gripper.
     Kinematics: the published PR2 values (joint origins, axes and limits); collision geometry is
     primitive (boxes, spheres, capsules). The real gripper's fingers turn; these slide (a parallel jaw,
     0 to 45 mm each side). Frames follow ROS: x forward, y left, z up; metres, radians, kilograms. -->
<robot name="pr2">
  <link name="base_footprint">
  </link>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.10"/>
      <mass value="116.0"/>
      <inertia ixx="5.65" ixy="0" ixz="0" iyy="5.65" iyz="0" izz="8.6"/>
    </inertial>
    <visual name="base_visual">
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><box size="0.668 0.668 0.30"/></geometry>
    </visual>
    <collision name="base_collision">
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><box size="0.668 0.668 0.30"/></geometry>
    </collision>
  </link>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.051" rpy="0 0 0"/>
  </joint>
  <link name="torso_lift_link">
    <inertial>
      <origin xyz="-0.05 0 -0.35"/>
      <mass value="36.2"/>
      <inertia ixx="2.8" ixy="0" ixz="0" iyy="2.6" iyz="0" izz="0.6"/>
    </inertial>
    <visual name="torso_visual">
      <origin xyz="-0.05 0 -0.35" rpy="0 0 0"/>
      <geometry><box size="0.30 0.20 0.70"/></geometry>
    </visual>
    <collision name="torso_collision">
      <origin xyz="-0.05 0 -0.35" rpy="0 0 0"/>
      <geometry><box size="0.30 0.20 0.70"/></geometry>
    </collision>
  </link>
  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="torso_lift_link"/>
    <origin xyz="-0.05 0 0.739675" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.31" velocity="0.013" effort="10000"/>
  </joint>
  <link name="r_shoulder_pan_link">
    <inertial>
      <origin xyz="0 0 -0.1"/>
      <mass value="25.8"/>
      <inertia ixx="0.87" ixy="0" ixz="0" iyy="0.87" iyz="0" izz="0.32"/>
    </inertial>
    <visual name="shoulder_visual">
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </visual>
    <collision name="shoulder_collision">
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
  </link>
  <joint name="r_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="r_shoulder_pan_link"/>
    <origin xyz="0 -0.188 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.2854" upper="0.7146" velocity="2.088" effort="30"/>
  </joint>
  <link name="r_shoulder_lift_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="2.75"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
    <visual name="shoulder_lift_visual">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </visual>
    <collision name="shoulder_lift_collision">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <joint name="r_shoulder_lift_joint" type="revolute">
    <parent link="r_shoulder_pan_link"/>
    <child link="r_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" velocity="2.082" effort="30"/>
  </joint>
  <link name="r_upper_arm_link">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.09"/>
    </inertial>
    <visual name="upper_arm_visual">
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.06" length="0.22"/></geometry>
    </visual>
    <collision name="upper_arm_collision">
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.06" length="0.22"/></geometry>
    </collision>
  </link>
  <joint name="r_upper_arm_roll_joint" type="revolute">
    <parent link="r_shoulder_lift_link"/>
    <child link="r_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.9" upper="0.8" velocity="3.27" effort="30"/>
  </joint>
  <link name="r_elbow_flex_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.9"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
    <visual name="elbow_visual">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </visual>
    <collision name="elbow_collision">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
  </link>
  <joint name="r_elbow_flex_joint" type="revolute">
    <parent link="r_upper_arm_link"/>
    <child link="r_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0.0" velocity="3.3" effort="30"/>
  </joint>
  <link name="r_forearm_link">
    <inertial>
      <origin xyz="0.16 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
    <visual name="forearm_visual">
      <origin xyz="0.16 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.045" length="0.18"/></geometry>
    </visual>
    <collision name="forearm_collision">
      <origin xyz="0.16 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.045" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="r_forearm_roll_joint" type="continuous">
    <parent link="r_elbow_flex_link"/>
    <child link="r_forearm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit velocity="3.6" effort="30"/>
  </joint>
  <link name="r_wrist_flex_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.61"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <visual name="wrist_visual">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </visual>
    <collision name="wrist_collision">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>
  <joint name="r_wrist_flex_joint" type="revolute">
    <parent link="r_forearm_link"/>
    <child link="r_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="0.0" velocity="3.078" effort="10"/>
  </joint>
  <link name="r_gripper_palm_link">
    <inertial>
      <origin xyz="0.06 0 0"/>
      <mass value="0.58"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
    <visual name="palm_visual">
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.08 0.05"/></geometry>
    </visual>
    <collision name="palm_collision">
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.08 0.05"/></geometry>
    </collision>
  </link>
  <joint name="r_wrist_roll_joint" type="continuous">
    <parent link="r_wrist_flex_link"/>
    <child link="r_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit velocity="3.6" effort="10"/>
  </joint>
  <link name="r_gripper_l_finger_link">
    <inertial>
      <origin xyz="0.03 0.005 0"/>
      <mass value="0.1"/>
      <inertia ixx="2e-05" ixy="0" ixz="0" iyy="2e-05" iyz="0" izz="2e-05"/>
    </inertial>
    <visual name="l_finger_visual">
      <origin xyz="0.0325 0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.065 0.01 0.03"/></geometry>
    </visual>
    <collision name="l_finger_collision">
      <origin xyz="0.0325 0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.065 0.01 0.03"/></geometry>
    </collision>
  </link>
  <joint name="r_gripper_l_finger_joint" type="prismatic">
    <parent link="r_gripper_palm_link"/>
    <child link="r_gripper_l_finger_link"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.045" velocity="0.2" effort="100"/>
  </joint>
  <link name="r_gripper_r_finger_link">
    <inertial>
      <origin xyz="0.03 -0.005 0"/>
      <mass value="0.1"/>
      <inertia ixx="2e-05" ixy="0" ixz="0" iyy="2e-05" iyz="0" izz="2e-05"/>
    </inertial>
    <visual name="r_finger_visual">
      <origin xyz="0.0325 -0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.065 0.01 0.03"/></geometry>
    </visual>
    <collision name="r_finger_collision">
      <origin xyz="0.0325 -0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.065 0.01 0.03"/></geometry>
    </collision>
  </link>
  <joint name="r_gripper_r_finger_joint" type="prismatic">
    <parent link="r_gripper_palm_link"/>
    <child link="r_gripper_r_finger_link"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.045" velocity="0.2" effort="100"/>
  </joint>
  <link name="r_gripper_tool_frame">
  </link>
  <joint name="r_gripper_tool_joint" type="fixed">
    <parent link="r_gripper_palm_link"/>
    <child link="r_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
  <transmission name="torso_lift_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="torso_lift_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="torso_lift_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="r_shoulder_pan_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="r_shoulder_pan_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="r_shoulder_pan_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="r_shoulder_lift_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="r_shoulder_lift_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="r_shoulder_lift_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="r_upper_arm_roll_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="r_upper_arm_roll_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="r_upper_arm_roll_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="r_elbow_flex_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="r_elbow_flex_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="r_elbow_flex_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="r_forearm_roll_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="r_forearm_roll_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="r_forearm_roll_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="r_wrist_flex_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="r_wrist_flex_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="r_wrist_flex_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="r_wrist_roll_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="r_wrist_roll_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="r_wrist_roll_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="r_gripper_l_finger_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="r_gripper_l_finger_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="r_gripper_l_finger_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="r_gripper_r_finger_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="r_gripper_r_finger_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="r_gripper_r_finger_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
</robot>
