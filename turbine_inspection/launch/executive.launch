<launch>
  <!-- The mission executive (executive_node) in the current namespace, relative topics:
       odometry, tracker/*, trigger/*, gimbal/pitch_command; turbine parameters from
       trajectory_gen's YAML under ~trajectory. Included by launch/drone.launch and demo.launch. -->
  <arg name="tracker" default="topp" doc="topp (LARICS uav_ros_tracker TOPP tracker) or pose (tracker/input_pose only)"/>
  <arg name="match_topic" default="/turbine_matching/matcher/match_out" doc="turbine_matching/TurbineMatch topic of the matcher"/>
  <arg name="turbine_publisher" default="" doc="node name the TurbineMatch must come from (empty: not checked)"/>
  <arg name="odometry_topic" default="odometry" doc="nav_msgs/Odometry of the UAV (LARICS: mavros/global_position/local)"/>
  <arg name="trigger_ns" default="trigger_bridge" doc="namespace of the trigger's arm/disarm services and shots_out"/>
  <arg name="progress_file" default="" doc="JSON file of the stations done (empty: not kept; a restart starts again)"/>
  <arg name="trajectory_config" default="$(find trajectory_gen)/config/trajectory.yaml" doc="trajectory_gen YAML: turbine dimensions and inspection parameters (the trajectory node's)"/>
  <arg name="farm_turbine_cmd" default="" doc="command printing one turbine dimension per call (turbine_inspection/scripts/farm_turbine FARM_FILE ID): when set, trajectory/turbine/* comes from the farm file (as the trajectory node's)"/>
  <arg name="world_frame" default="world" doc="frame of the legs (odometry frame)"/>
  <arg name="output" default="screen" doc="roslaunch output of the node"/>
  <node pkg="turbine_inspection" type="executive_node" name="executive" output="$(arg output)">
    <rosparam command="load" file="$(find turbine_inspection)/config/executive.yaml"/>
    <rosparam command="load" file="$(arg trajectory_config)" ns="trajectory"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine/hub_height" type="double" command="$(arg farm_turbine_cmd) hub_height"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine/rotor_radius" type="double" command="$(arg farm_turbine_cmd) rotor_radius"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine/rotor_width" type="double" command="$(arg farm_turbine_cmd) rotor_width"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine/rotor_overhang" type="double" command="$(arg farm_turbine_cmd) rotor_overhang"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine/rotor_tilt_deg" type="double" command="$(arg farm_turbine_cmd) rotor_tilt_deg"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine/tower_diameter_foot" type="double" command="$(arg farm_turbine_cmd) tower_diameter_foot"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine/tower_diameter_top" type="double" command="$(arg farm_turbine_cmd) tower_diameter_top"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine/nacelle_length" type="double" command="$(arg farm_turbine_cmd) nacelle_length"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine/nacelle_width" type="double" command="$(arg farm_turbine_cmd) nacelle_width"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine/nacelle_height" type="double" command="$(arg farm_turbine_cmd) nacelle_height"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="trajectory/turbine/hub_diameter" type="double" command="$(arg farm_turbine_cmd) hub_diameter"/>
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
