<launch>
  <!-- The laser-to-shutter loop on the UAV: serial bridge to the trigger board + image tagger. -->
  <arg name="port" default="/dev/ttyACM0" doc="serial device of the trigger board (Mega 2560 USB)"/>
  <arg name="image_topic" default="/camera/image_raw" doc="camera images (sensor_msgs/Image)"/>
  <arg name="gimbal_pitch_topic" default="/gimbal/pitch" doc="gimbal pitch (std_msgs/Float64, rad, negative = down)"/>
  <arg name="output_dir" default="/tmp/camera_trigger_images" doc="where the tagger writes images + sidecars"/>
  <arg name="trajectory_csv" default="" doc="trajectory_gen CSV for station ids ('' = none)"/>
  <arg name="trajectory_frame" default="turbine" doc="frame of the CSV positions: turbine | world"/>
  <arg name="world_frame" default="world" doc="odometry / map frame"/>
  <arg name="base_frame" default="base_link" doc="UAV body frame"/>
  <arg name="turbine_frame" default="turbine" doc="frame published by turbine_matching"/>
  <arg name="with_tagger" default="true" doc="also run image_tagger"/>
  <arg name="match_topic" default="/turbine_matching/matcher/match_out" doc="turbine_matching/TurbineMatch of the matcher (the bridge arms only on a fresh accepted match)"/>
  <arg name="rotor_state_topic" default="/turbine_matching/rotor_state" doc="turbine_matching/RotorState (the bridge seeds the board's predictive mode from it; docs/CONTRACTS.md 6)"/>
  <arg name="seed_enabled" default="true" doc="seed the board's predictive mode from the rotor state (false: reactive / learned modes only)"/>
  <arg name="shutter_lag_ms" default="80" doc="ms, the camera's shutter lag: predictive pulses lead the blade by it"/>
  <arg name="turbine_publisher" default="/turbine_matching/turbine_matching_manager" doc="the only trusted publisher of world -> turbine (node name on the master; a nodelet's manager)"/>

  <arg name="turbine_file" default="$(find turbine_description)/config/turbines/default.yaml" doc="the turbine's dimensions (turbine_description config/turbines/*.yaml: every dimension, units in the file; default the paper's 45 m / 30 m turbine), loaded into ~turbine of the bridge and the tagger; unused when farm_turbine_cmd is set"/>
  <arg name="farm_turbine_cmd" default="" doc="command printing every turbine dimension as one YAML mapping (turbine_inspection/scripts/farm_turbine FARM_FILE ID --dimensions): when set, turbine/* comes from the farm file instead of turbine_file"/>

  <node pkg="camera_trigger" type="trigger_bridge" name="trigger_bridge" output="screen">
    <rosparam command="load" file="$(find camera_trigger)/config/trigger_bridge.yaml"/>
    <rosparam if="$(eval farm_turbine_cmd == '')" command="load" file="$(arg turbine_file)" ns="turbine"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine" type="yaml" command="$(arg farm_turbine_cmd)"/>
    <param name="port" value="$(arg port)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="turbine_frame" value="$(arg turbine_frame)"/>
    <param name="turbine_publisher" value="$(arg turbine_publisher)"/>
    <remap from="~gimbal_pitch_in" to="$(arg gimbal_pitch_topic)"/>
    <param name="seed/enabled" value="$(arg seed_enabled)"/>
    <param name="shutter_lag_ms" value="$(arg shutter_lag_ms)"/>
    <remap from="~match_in" to="$(arg match_topic)"/>
    <remap from="~rotor_state_in" to="$(arg rotor_state_topic)"/>
  </node>

  <node if="$(arg with_tagger)" pkg="camera_trigger" type="image_tagger" name="image_tagger" output="screen">
    <rosparam command="load" file="$(find camera_trigger)/config/image_tagger.yaml"/>
    <rosparam if="$(eval farm_turbine_cmd == '')" command="load" file="$(arg turbine_file)" ns="turbine"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine" type="yaml" command="$(arg farm_turbine_cmd)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="trajectory_csv" value="$(arg trajectory_csv)"/>
    <param name="trajectory_frame" value="$(arg trajectory_frame)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="turbine_frame" value="$(arg turbine_frame)"/>
    <remap from="image_in" to="$(arg image_topic)"/>
    <remap from="shots_in" to="trigger_bridge/shots_out"/>
    <remap from="gimbal_pitch_in" to="$(arg gimbal_pitch_topic)"/>
  </node>
</launch>
