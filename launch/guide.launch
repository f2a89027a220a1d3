<?xml version="1.0"?>
<!-- The whole graph of scripts/bringup under roslaunch: robot.launch (the robot's nodes) and
     emulator.launch (the emulated hardware, walker and world), sim time. Start it with
     scripts/launch (loopback-only sockets, the checkout as ROS_PACKAGE_PATH; README), then send
     a goal on /move_base_simple/goal. The bringup's own supervision, goal and report are not
     here: scripts/bringup does those. -->
<launch>
  <arg name="scenario" default="corridor_two_turns"/>
  <arg name="subject" default="1"/>
  <arg name="seed" default="0"/>
  <arg name="condition" default="adaptive"/>
  <arg name="planner" default="obstacle_avoidance"/>
  <arg name="targets_file" default=""/>
  <arg name="map_file" default=""/>
  <arg name="human_pose_source" default="legs_tracker"/>
  <arg name="safety_supervisor" default="false"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="output_dir" default=""/>
  <arg name="use_sim_time" default="true"/>
  <arg name="rviz" default="false" doc="open config/rviz/guide.rviz"/>

  <include file="$(find adaptive_guide)/launch/robot.launch" pass_all_args="true"/>
  <include file="$(find adaptive_guide)/launch/emulator.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="subject" value="$(arg subject)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="use_sim_time" value="$(arg use_sim_time)"/>
  </include>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find adaptive_guide)/config/rviz/guide.rviz"/>
</launch>
