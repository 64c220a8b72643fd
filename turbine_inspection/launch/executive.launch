<launch>
  <!-- The mission executive (executive_node) in the current namespace, relative topics:
       odometry, tracker/*, trigger/*, gimbal/pitch_command; inspection parameters from
       trajectory_gen's YAML and the turbine from turbine_file (or the farm file) under ~trajectory. Included by launch/drone.launch and demo.launch. -->
  <arg name="tracker" default="topp" doc="topp (LARICS uav_ros_tracker TOPP tracker) or pose (tracker/input_pose only)"/>
  <arg name="match_topic" default="/turbine_matching/matcher/match_out" doc="turbine_matching/TurbineMatch topic of the matcher"/>
  <arg name="turbine_publisher" default="" doc="node name the TurbineMatch must come from (empty: not checked)"/>
  <arg name="odometry_topic" default="odometry" doc="nav_msgs/Odometry of the UAV (LARICS: mavros/global_position/local)"/>
  <arg name="trigger_ns" default="trigger_bridge" doc="namespace of the trigger's arm/disarm services and shots_out"/>
  <arg name="progress_file" default="" doc="JSON file of the stations done (empty: not kept; a restart starts again)"/>
  <arg name="trajectory_config" default="$(find trajectory_gen)/config/trajectory.yaml" doc="trajectory_gen YAML: inspection parameters (the trajectory node's)"/>
  <arg name="turbine_file" default="$(find turbine_description)/config/turbines/default.yaml" doc="the turbine's dimensions (turbine_description config/turbines/*.yaml: every dimension, units in the file; default the paper's 45 m / 30 m turbine), loaded into ~trajectory/turbine (as the trajectory node's); unused when farm_turbine_cmd is set"/>
  <arg name="farm_turbine_cmd" default="" doc="command printing every turbine dimension as one YAML mapping (turbine_inspection/scripts/farm_turbine FARM_FILE ID --dimensions): when set, trajectory/turbine/* comes from the farm file instead of turbine_file"/>
  <arg name="world_frame" default="world" doc="frame of the legs (odometry frame)"/>
  <arg name="output" default="screen" doc="roslaunch output of the node"/>
  <node pkg="turbine_inspection" type="executive_node" name="executive" output="$(arg output)">
    <rosparam command="load" file="$(find turbine_inspection)/config/executive.yaml"/>
    <rosparam command="load" file="$(arg trajectory_config)" ns="trajectory"/>
    <rosparam if="$(eval farm_turbine_cmd == '')" command="load" file="$(arg turbine_file)" ns="trajectory/turbine"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine" type="yaml" command="$(arg farm_turbine_cmd)"/>
    <param name="tracker" value="$(arg tracker)"/>
    <param name="turbine_publisher" value="$(arg turbine_publisher)"/>
    <param name="progress_file" value="$(arg progress_file)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <remap from="~match_in" to="$(arg match_topic)"/>
    <remap from="odometry" to="$(arg odometry_topic)"/>
    <remap from="trigger/arm" to="$(arg trigger_ns)/arm"/>
    <remap from="trigger/disarm" to="$(arg trigger_ns)/disarm"/>
    <remap from="trigger/shots_in" to="$(arg trigger_ns)/shots_out"/>
  </node>
</launch>
