<?xml version="1.0"?>
<!-- The whole graph of scripts/bringup under roslaunch, and its walk: robot.launch (the robot's
     nodes), emulator.launch (the emulated hardware, walker and world, sim time) and
     nodes/goal_sender, which sends the run's goal once the graph is up (the scenario's goal,
     the targets file's last target, or a place name with destination:=NAME), as the bringup's
     monitor does. Start it with scripts/launch (README): it plans what XML cannot compute,
     as scripts/bringup plans (bringup/launch_plan.py): map_file (the scenario's map, or one
     written from its walls and boxes), targets_file (planner:=reference), output_dir (the run
     folder runs/<id>-launch/) and destination_node (the map has a places file); it also keeps
     every socket on loopback. The bringup's supervision, judge and report are not here. -->
<launch>
  <arg name="scenario" default="corridor_two_turns" doc="config/scenarios/NAME.yaml"/>
  <arg name="scenario_file" default="$(find adaptive_guide)/config/scenarios/$(arg scenario).yaml"/>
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
  <arg name="map_odom" default="true"/>
  <arg name="destination_node" default="false"/>
  <arg name="destination" default="" doc="a place name: the walk goes there (nodes/destination)"/>
  <arg name="send_goal" default="true" doc="nodes/goal_sender sends the run's goal"/>
  <arg name="rviz" default="false" doc="open config/rviz/guide.rviz"/>

  <include file="$(find adaptive_guide)/launch/robot.launch">
    <arg name="condition" value="$(arg condition)"/>
    <arg name="planner" value="$(arg planner)"/>
    <arg name="targets_file" value="$(arg targets_file)"/>
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="human_pose_source" value="$(arg human_pose_source)"/>
    <arg name="safety_supervisor" value="$(arg safety_supervisor)"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
    <arg name="use_sim_time" value="$(arg use_sim_time)"/>
    <arg name="map_odom" value="$(arg map_odom)"/>
    <arg name="destination_node" value="$(arg destination_node)"/>
  </include>
  <include file="$(find adaptive_guide)/launch/emulator.launch">
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="subject" value="$(arg subject)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="use_sim_time" value="$(arg use_sim_time)"/>
    <!-- robot.launch's robot_state_publisher publishes the links (one parent per tf frame) -->
    <arg name="publish_robot_tf" value="false"/>
  </include>

  <!-- the goal, once the guidance chain (and the planner's costmap, the supervisor's state)
       has spoken: the first messages scripts/bringup waits for -->
  <node if="$(arg send_goal)" pkg="adaptive_guide" type="goal_sender" name="goal_sender">
    <rosparam command="load" file="$(find adaptive_guide)/config/goal_sender.yaml"/>
    <param name="scenario" type="str" value="$(arg scenario_file)"/>
    <param name="targets_file" type="str"
           value="$(eval '' if arg('planner') == 'obstacle_avoidance' else arg('targets_file'))"/>
    <param name="destination" type="str" value="$(arg destination)"/>
    <rosparam param="wait_for_topics" subst_value="true">$(eval ['/ground_truth/human_pose', '/human_guidance/human_desired_pose', '/cartesian_impedance_controller/equilibrium_pose'] + ['/obstacle_avoidance/costmap'] * (planner == 'obstacle_avoidance') + ['/safety/state'] * (str(safety_supervisor).lower() == 'true'))</rosparam>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find adaptive_guide)/config/rviz/guide.rviz"/>
</launch>
