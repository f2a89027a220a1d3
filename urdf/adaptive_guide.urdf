<?xml version="1.0"?>
<!--
  adaptive_guide robot: omnidirectional base (SUMMIT-XL STEEL class, as on the MOCA platform)
  carrying a 7-DoF arm with the Franka Emika Panda's kinematics, limits and inertias, and a
  handle `ee_link` that the guided person holds.

  Used as is by KDL (kdl_parser), pinocchio and PyBullet. Units: m, kg, kg m^2, rad, N m.
  Frames (REP-105): base_link is the massless root (KDL ignores root inertia), x forward, z up,
  on the ground plane between the wheels.

  Base dimensions (SUMMIT-XL STEEL data sheet class):
    chassis 0.978 m long x 0.615 m wide, top at 0.531 m, 105 kg;
    four omni (mecanum) wheels of radius 0.127 m at x = +-0.32 m, y = +-0.25 m.
  Arm: arm_link0 on a 0.05 m riser at x = -0.20 m on the chassis top (z = 0.581 m), yawed by pi
    so that the arm's x axis points backwards, towards the person walking behind the robot.
  Handle: ee_link 0.10 m beyond the Panda flange (link8), about 0.95 m above the ground in the
    default posture (adaptive_guide.robot_description.DEFAULT_ARM_POSTURE: 0.80 m behind the
    base centre, handle pointing down), where a standing adult's hand rests when it holds a
    guide.
  Lasers: front_laser at the front-left corner, rear_laser at the rear-right corner, at 0.28 m
    (leg height), each yawed 45 deg outwards so that the two 270 deg fields cover 360 deg.
  Panda kinematics, joint limits, velocity and torque limits: Franka Emika data sheet;
  link inertias: the identified parameters of Gaz et al. (RA-L 2019) as shipped in
  franka_description.
-->
<robot name="adaptive_guide">

  <!-- ============================ mobile base ============================ -->
  <link name="base_link"/>

  <joint name="base_body_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base_body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="base_body">
    <inertial>
      <origin xyz="0 0 0.30" rpy="0 0 0"/>
      <mass value="105.0"/>
      <!-- solid box 0.978 x 0.615 x 0.40 -->
      <inertia ixx="4.710" ixy="0" ixz="0" iyy="9.770" iyz="0" izz="11.678"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.331" rpy="0 0 0"/>
      <geometry><box size="0.978 0.615 0.40"/></geometry>
      <!-- rviz draws the chassis in this colour (the snapshot test looks for it) -->
      <material name="guide_orange"><color rgba="1.0 0.45 0.0 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.331" rpy="0 0 0"/>
      <geometry><box size="0.978 0.615 0.40"/></geometry>
    </collision>
  </link>

  <joint name="wheel_front_left_joint" type="fixed">
    <parent link="base_body"/>
    <child link="wheel_front_left"/>
    <origin xyz="0.32 0.25 0.127" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="wheel_front_left">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.008"/>
    </inertial>
    <visual><geometry><cylinder radius="0.127" length="0.10"/></geometry></visual>
  </link>
  <joint name="wheel_front_right_joint" type="fixed">
    <parent link="base_body"/>
    <child link="wheel_front_right"/>
    <origin xyz="0.32 -0.25 0.127" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="wheel_front_right">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.008"/>
    </inertial>
    <visual><geometry><cylinder radius="0.127" length="0.10"/></geometry></visual>
  </link>
  <joint name="wheel_rear_left_joint" type="fixed">
    <parent link="base_body"/>
    <child link="wheel_rear_left"/>
    <origin xyz="-0.32 0.25 0.127" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="wheel_rear_left">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.008"/>
    </inertial>
    <visual><geometry><cylinder radius="0.127" length="0.10"/></geometry></visual>
  </link>
  <joint name="wheel_rear_right_joint" type="fixed">
    <parent link="base_body"/>
    <child link="wheel_rear_right"/>
    <origin xyz="-0.32 -0.25 0.127" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="wheel_rear_right">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.008"/>
    </inertial>
    <visual><geometry><cylinder radius="0.127" length="0.10"/></geometry></visual>
  </link>

  <joint name="front_laser_joint" type="fixed">
    <parent link="base_body"/>
    <child link="front_laser"/>
    <origin xyz="0.45 0.27 0.28" rpy="0 0 0.7853981633974483"/>
  </joint>
  <link name="front_laser">
    <!-- a scanner head: a token inertia so that PyBullet does not invent 1 kg -->
    <inertial>
      <mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>
  <joint name="rear_laser_joint" type="fixed">
    <parent link="base_body"/>
    <child link="rear_laser"/>
    <origin xyz="-0.45 -0.27 0.28" rpy="0 0 -2.356194490192345"/>
  </joint>
  <link name="rear_laser">
    <!-- a scanner head: a token inertia so that PyBullet does not invent 1 kg -->
    <inertial>
      <mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>

  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_body"/>
    <child link="arm_mount"/>
    <origin xyz="-0.20 0 0.531" rpy="0 0 0"/>
  </joint>
  <link name="arm_mount">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.007"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.05"/></geometry>
    </collision>
  </link>

  <!-- ================================ arm ================================ -->
  <joint name="arm_base_joint" type="fixed">
    <parent link="arm_mount"/>
    <child link="arm_link0"/>
    <origin xyz="0 0 0.05" rpy="0 0 3.141592653589793"/>
  </joint>
  <link name="arm_link0">
    <inertial>
      <origin xyz="-0.041018 -0.00014 0.049974" rpy="0 0 0"/>
      <mass value="0.629769"/>
      <inertia ixx="0.00315" ixy="8.2904e-07" ixz="0.00015" iyy="0.00388" iyz="8.2299e-06" izz="0.004285"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
    </collision>
  </link>

  <joint name="arm_joint1" type="revolute">
    <parent link="arm_link0"/>
    <child link="arm_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="arm_link1">
    <inertial>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="arm_joint2" type="revolute">
    <parent link="arm_link1"/>
    <child link="arm_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <link name="arm_link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704" izz="0.025995"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.1 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.1 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="arm_joint3" type="revolute">
    <parent link="arm_link2"/>
    <child link="arm_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="arm_link3">
    <inertial>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805" izz="0.01083"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.2"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="arm_joint4" type="revolute">
    <parent link="arm_link3"/>
    <child link="arm_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <link name="arm_link4">
    <inertial>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641" izz="0.028323"/>
    </inertial>
    <visual>
      <origin xyz="-0.04 0.1 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.2"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.04 0.1 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="arm_joint5" type="revolute">
    <parent link="arm_link4"/>
    <child link="arm_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="arm_link5">
    <inertial>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229" izz="0.008627"/>
    </inertial>
    <visual>
      <origin xyz="0 0.04 -0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.22"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.04 -0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.22"/></geometry>
    </collision>
  </link>

  <joint name="arm_joint6" type="revolute">
    <parent link="arm_link5"/>
    <child link="arm_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <link name="arm_link6">
    <inertial>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341" izz="0.005433"/>
    </inertial>
    <visual>
      <origin xyz="0.04 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.04 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
    </collision>
  </link>

  <joint name="arm_joint7" type="revolute">
    <parent link="arm_link6"/>
    <child link="arm_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="arm_link7">
    <inertial>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741" izz="0.004815"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry>
    </collision>
  </link>

  <!-- Panda flange (link8) and the handle the person holds. -->
  <joint name="arm_flange_joint" type="fixed">
    <parent link="arm_link7"/>
    <child link="arm_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="arm_link8">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.30"/>
      <!-- handle: a 0.30 kg grip, cylinder r = 0.02 m, l = 0.10 m -->
      <inertia ixx="0.00028" ixy="0" ixz="0" iyy="0.00028" iyz="0" izz="0.00006"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.10"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.10"/></geometry>
    </collision>
  </link>
  <joint name="ee_joint" type="fixed">
    <parent link="arm_link8"/>
    <child link="ee_link"/>
    <origin xyz="0 0 0.10" rpy="0 0 0"/>
  </joint>
  <link name="ee_link">
    <inertial>
      <mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
</robot>
