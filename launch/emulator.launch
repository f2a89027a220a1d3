<?xml version="1.0"?>
<!-- The emulator alone (docs/emulator.md): the robot's hardware, the walker, the world, /clock.
     Its YAML in its private namespace, the run's overrides on top, as scripts/bringup does. -->
<launch>
  <arg name="scenario" default="corridor_two_turns" doc="config/scenarios/NAME.yaml"/>
  <arg name="scenario_file" default="$(find adaptive_guide)/config/scenarios/$(arg scenario).yaml"
       doc="a scenario YAML path (instead of a name)"/>
  <arg name="subject" default="1" doc="emulated walker 1..12 (0: the nominal walker)"/>
  <arg name="seed" default="0"/>
  <arg name="real_time_factor" default="1.0" doc="1 = wall time, 0 = as fast as possible"/>
  <arg name="use_sim_time" default="true"/>
  <arg name="publish_robot_tf" default="true"
       doc="tf of the lasers, arm_link0, ee_link; false where robot_state_publisher publishes them"/>
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <node pkg="adaptive_guide" type="emulator" name="emulator" required="true" output="log">
    <rosparam command="load" file="$(find adaptive_guide)/config/emulator.yaml"/>
    <param name="scenario" type="str" value="$(arg scenario_file)"/>
    <param name="subject_id" type="int" value="$(arg subject)"/>
    <param name="seed" type="int" value="$(arg seed)"/>
    <param name="real_time_factor" type="double" value="$(arg real_time_factor)"/>
    <param name="publish_robot_tf" type="bool" value="$(arg publish_robot_tf)"/>
  </node>
</launch>
