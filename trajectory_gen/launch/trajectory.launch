<launch>
  <!-- The inspection trajectory around the turbine, relative to the accepted turbine TF. -->
  <arg name="config" default="$(find trajectory_gen)/config/trajectory.yaml"
       doc="YAML with the turbine dimensions and inspection parameters (units in its comments)"/>
  <arg name="world_frame" default="world" doc="fixed frame the trajectory is built and published in"/>
  <arg name="turbine_frame" default="turbine" doc="child frame of the accepted turbine TF"/>
  <arg name="output_dir" default="/tmp/trajectory_gen"
       doc="directory for trajectory_world.csv and trajectory_turbine.csv (empty: do not write)"/>
  <arg name="tracker_topic" default="tracker/input_trajectory"
       doc="MultiDOFJointTrajectory input of the trajectory tracker"/>
  <arg name="output" default="screen" doc="roslaunch output of the node (screen or log)"/>
  <arg name="match_topic" default="/turbine_matching/matcher/match_out" doc="turbine_matching/TurbineMatch of the matcher (the node acts only on a fresh accepted match)"/>
  <arg name="turbine_publisher" default="/turbine_matching/turbine_matching_manager" doc="the only trusted publisher of world -> turbine (node name on the master; a nodelet's manager)"/>
  <arg name="farm_turbine_cmd" default="" doc="command printing one turbine dimension per call (turbine_inspection/scripts/farm_turbine FARM_FILE ID): when set, turbine/* comes from the farm file instead of config"/>

  <node pkg="trajectory_gen" type="trajectory_node" name="trajectory_node" output="$(arg output)"
        required="false">
    <rosparam command="load" file="$(arg config)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="turbine_frame" value="$(arg turbine_frame)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="turbine_publisher" value="$(arg turbine_publisher)"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine/hub_height" type="double" command="$(arg farm_turbine_cmd) hub_height"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine/rotor_radius" type="double" command="$(arg farm_turbine_cmd) rotor_radius"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine/rotor_width" type="double" command="$(arg farm_turbine_cmd) rotor_width"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine/rotor_overhang" type="double" command="$(arg farm_turbine_cmd) rotor_overhang"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine/rotor_tilt_deg" type="double" command="$(arg farm_turbine_cmd) rotor_tilt_deg"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine/tower_diameter_foot" type="double" command="$(arg farm_turbine_cmd) tower_diameter_foot"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine/tower_diameter_top" type="double" command="$(arg farm_turbine_cmd) tower_diameter_top"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine/nacelle_length" type="double" command="$(arg farm_turbine_cmd) nacelle_length"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine/nacelle_width" type="double" command="$(arg farm_turbine_cmd) nacelle_width"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine/nacelle_height" type="double" command="$(arg farm_turbine_cmd) nacelle_height"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine/hub_diameter" type="double" command="$(arg farm_turbine_cmd) hub_diameter"/>
    <remap from="tracker/input_trajectory" to="$(arg tracker_topic)"/>
    <remap from="~match_in" to="$(arg match_topic)"/>
  </node>
</launch>
