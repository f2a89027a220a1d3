<?xml version="1.0"?>
<!-- The nodes that would run on the real robot (no emulator, no ground truth): the legs tracker,
     the map and the planner, the guidance chain, the safety supervisor (optional) and
     robot_state_publisher. Each node's config/<node>.yaml in its private namespace, the run's
     overrides on top: the same parameters as scripts/bringup's plan (bringup/planning.py;
     test/ros/test_launch_graph.py compares the two). -->
<launch>
  <arg name="condition" default="adaptive" doc="adaptive | baseline (adaptive_pulling's mode)"/>
  <arg name="planner" default="obstacle_avoidance"
       doc="obstacle_avoidance (the planner node), else a predefined trajectory in targets_file"/>
  <arg name="targets_file" default=""
       doc="with planner != obstacle_avoidance: X_B_targets CSV/YAML for human_guidance"/>
  <arg name="map_file" default=""
       doc="map_server YAML served on /map; empty: no map_publisher (the lasers-only window)"/>
  <arg name="human_pose_source" default="legs_tracker"
       doc="legs_tracker | ground_truth (no tracker: /human_pose comes from elsewhere)"/>
  <arg name="safety_supervisor" default="false"/>
  <arg name="output_dir" default=""
       doc="the speech node's WAVs and speech.jsonl; &quot;&quot;: $ROS_LOG_DIR/speech (scripts/bringup: the run folder)"/>
  <arg name="map_odom" default="true"
       doc="nodes/map_odom publishes tf map -> odom (config/map_odom.yaml; the emulator's odom is the map frame); false when a localiser publishes it"/>
  <arg name="destination_node" default="false"
       doc="nodes/destination with map_file's places (config/destination.yaml; scripts/launch sets it when the map has a places file)"/>
  <arg name="use_sim_time" default="true"/>
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <arg name="cfg" value="$(find adaptive_guide)/config"/>
  <arg name="with_planner" value="$(eval arg('planner') == 'obstacle_avoidance')"/>

  <!-- the URDF for robot_state_publisher (tf of every arm link from /joint_states) and rviz -->
  <param name="robot_description" textfile="$(find adaptive_guide)/urdf/adaptive_guide.urdf"/>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
    <param name="publish_frequency" type="double" value="50.0"/>
  </node>

  <node if="$(eval arg('human_pose_source') == 'legs_tracker')"
        pkg="adaptive_guide" type="legs_tracker" name="legs_tracker" required="true">
    <rosparam command="load" file="$(arg cfg)/legs_tracker.yaml"/>
  </node>

  <group if="$(arg with_planner)">
    <node if="$(eval arg('map_file') != '')"
          pkg="adaptive_guide" type="map_publisher" name="map_publisher" required="true">
      <rosparam command="load" file="$(arg cfg)/map_publisher.yaml"/>
      <param name="map_file" type="str" value="$(arg map_file)"/>
    </node>
    <node pkg="adaptive_guide" type="obstacle_avoidance" name="obstacle_avoidance"
          required="true">
      <rosparam command="load" file="$(arg cfg)/obstacle_avoidance.yaml"/>
    </node>
  </group>

  <node pkg="adaptive_guide" type="human_guidance" name="human_guidance" required="true">
    <rosparam command="load" file="$(arg cfg)/human_guidance.yaml"/>
    <param if="$(arg with_planner)" name="targets_file" type="str" value=""/>
    <param unless="$(arg with_planner)" name="targets_file" type="str"
           value="$(arg targets_file)"/>
  </node>

  <node pkg="adaptive_guide" type="adaptive_pulling" name="adaptive_pulling" required="true">
    <rosparam command="load" file="$(arg cfg)/adaptive_pulling.yaml"/>
    <param name="mode" type="str" value="$(arg condition)"/>
  </node>

  <!-- with the supervisor, virtual_torques and base_admittance require its limit (a silent
       supervisor stops the base); with the ground truth as Σ_H there is no tracker status -->
  <node if="$(arg safety_supervisor)" pkg="adaptive_guide" type="safety_supervisor"
        name="safety_supervisor" required="true">
    <rosparam command="load" file="$(arg cfg)/safety_supervisor.yaml"/>
    <group if="$(eval arg('human_pose_source') == 'ground_truth')">
      <param name="tracker_lost/policy" value="off"/>
      <param name="tracker_coasting/policy" value="off"/>
    </group>
  </node>

  <node pkg="adaptive_guide" type="virtual_torques" name="virtual_torques" required="true">
    <rosparam command="load" file="$(arg cfg)/virtual_torques.yaml"/>
    <param if="$(arg safety_supervisor)" name="require_alpha_limit" value="true"/>
  </node>
  <node pkg="adaptive_guide" type="base_admittance" name="base_admittance" required="true">
    <rosparam command="load" file="$(arg cfg)/base_admittance.yaml"/>
    <param if="$(arg safety_supervisor)" name="require_alpha_limit" value="true"/>
  </node>

  <!-- the person's destination by name (docs/destination.md) -->
  <node if="$(arg destination_node)" pkg="adaptive_guide" type="destination" name="destination"
        required="true">
    <rosparam command="load" file="$(arg cfg)/destination.yaml"/>
    <param name="map_file" type="str" value="$(arg map_file)"/>
  </node>

  <!-- tf map -> odom (REP-105) where no localiser runs -->
  <node if="$(arg map_odom)" pkg="adaptive_guide" type="map_odom" name="map_odom">
    <rosparam command="load" file="$(arg cfg)/map_odom.yaml"/>
  </node>

  <!-- speech (docs/speech.md): the cues node says the walk, the speech node speaks -->
  <node pkg="adaptive_guide" type="speech" name="speech" required="true">
    <rosparam command="load" file="$(arg cfg)/speech.yaml"/>
    <param name="output_dir" type="str" value="$(arg output_dir)"/>
  </node>
  <node pkg="adaptive_guide" type="speech_cues" name="speech_cues" required="true">
    <rosparam command="load" file="$(arg cfg)/speech_cues.yaml"/>
  </node>
</launch>
