<launch>
  <!-- The inspection trajectory around the turbine, relative to the accepted turbine TF. -->
  <arg name="config" default="$(find trajectory_gen)/config/trajectory.yaml"
       doc="trajectory_node parameters: frames, guard, inspection (units in its comments; the turbine comes from turbine_file)"/>
  <arg name="world_frame" default="world" doc="fixed frame the trajectory is built and published in"/>
  <arg name="turbine_frame" default="turbine" doc="child frame of the accepted turbine TF"/>
  <arg name="output_dir" default="/tmp/trajectory_gen"
       doc="directory for trajectory_world.csv and trajectory_turbine.csv (empty: do not write)"/>
  <arg name="tracker_topic" default="tracker/input_trajectory"
       doc="MultiDOFJointTrajectory input of the trajectory tracker"/>
  <arg name="output" default="screen" doc="roslaunch output of the node (screen or log)"/>
  <arg name="match_topic" default="/turbine_matching/matcher/match_out" doc="turbine_matching/TurbineMatch of the matcher (the node acts only on a fresh accepted match)"/>
  <arg name="turbine_publisher" default="/turbine_matching/turbine_matching_manager" doc="the only trusted publisher of world -> turbine (node name on the master; a nodelet's manager)"/>
  <arg name="turbine_file" default="$(find turbine_description)/config/turbines/default.yaml" doc="the turbine's dimensions (turbine_description config/turbines/*.yaml: every dimension, units in the file; default the paper's 45 m / 30 m turbine), loaded into ~turbine; unused when farm_turbine_cmd is set"/>
  <arg name="farm_turbine_cmd" default="" doc="command printing every turbine dimension as one YAML mapping (turbine_inspection/scripts/farm_turbine FARM_FILE ID --dimensions): when set, turbine/* comes from the farm file instead of turbine_file"/>

  <node pkg="trajectory_gen" type="trajectory_node" name="trajectory_node" output="$(arg output)"
        required="false">
    <rosparam command="load" file="$(arg config)"/>
    <rosparam if="$(eval farm_turbine_cmd == '')" command="load" file="$(arg turbine_file)" ns="turbine"/>
    <param unless="$(eval farm_turbine_cmd == '')" name="turbine" type="yaml" command="$(arg farm_turbine_cmd)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="turbine_frame" value="$(arg turbine_frame)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="turbine_publisher" value="$(arg turbine_publisher)"/>
    <remap from="tracker/input_trajectory" to="$(arg tracker_topic)"/>
    <remap from="~match_in" to="$(arg match_topic)"/>
  </node>
</launch>
