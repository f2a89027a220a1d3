<?xml version="1.0"?>
<!-- The ROS package at the checkout's root: roslaunch and rospack find it through
     ROS_PACKAGE_PATH (scripts/launch and scripts/bringup point it here; no catkin workspace). -->
<package format="3">
  <name>adaptive_guide</name>
  <version>0.1.0</version>
  <description>A mobile manipulator guiding a blindfolded person: adaptive impedance and path
    planning (Balatti, Ozdamar, Sirintuna et al.), rospy nodes over ROS-free cores, a C++
    Cartesian impedance controller and a PyBullet emulator.</description>
  <maintainer email="adaptive_guide@example.invalid">adaptive_guide team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>cmake</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
</package>
