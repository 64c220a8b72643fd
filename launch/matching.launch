<launch>
  <!-- The turbine matching pipeline: four nodelets in one manager. Subscribes to a LiDAR cloud,
       broadcasts TF world_frame -> turbine_frame once a match is accepted.
       roslaunch launch/matching.launch points:=/velodyne_points turbine_file:=/path/to/my_turbine.yaml -->
  <arg name="points" default="/os_cloud_node/points" doc="sensor_msgs/PointCloud2 topic of the LiDAR (any driver of docs/CONTRACTS.md 3), any frame connected by TF to world_frame"/>
  <arg name="lidar_driver" default="auto" doc="point-time convention: auto (decided from each cloud's field name, type and values) | velodyne | ouster_example1 | ouster_example2 | ouster_ros | livox_ros_driver2 (docs/CONTRACTS.md 8.3)"/>
  <arg name="world_frame" default="world" doc="odometry / map frame the scans are registered in"/>
  <arg name="turbine_frame" default="turbine" doc="name of the broadcast turbine frame (origin at the tower foot, +x out of the rotor's front)"/>
  <arg name="body_frame" default="base_link" doc="UAV body frame, for the self-filter box"/>
  <arg name="turbine_file" default="$(find turbine_description)/config/turbines/default.yaml" doc="the turbine's dimensions (a turbine_description config/turbines/*.yaml file: every dimension, units in the file; default the paper's 45 m / 30 m turbine), loaded into matcher/turbine and rotor/turbine; unused when farm_turbine_cmd is set"/>
  <arg name="model_pcd" default="" doc="optional model PCD (e.g. models/pometeno_brdo.pcd); empty = build the model from the turbine's dimensions"/>
  <arg name="config" default="$(find turbine_matching)/config/matching.yaml" doc="pipeline parameters (units in the file)"/>
  <arg name="use_sim_time" default="false" doc="true when playing a bag with --clock"/>
  <arg name="farm_turbine_cmd" default="" doc="command printing every turbine dimension as one YAML mapping (turbine_inspection/scripts/farm_turbine FARM_FILE ID --dimensions): when set, the dimensions come from the farm file instead of turbine_file"/>
  <arg name="prior_enabled" default="false" doc="true: the turbine's farm position (prior_x_m, prior_y_m in world_frame) is the matcher's prior: candidates nearest first, farther than prior_radius_m refused (TurbineMatch.status says so)"/>
  <arg name="prior_x_m" default="0.0" doc="m, the turbine's tower foot in world_frame (used when prior_enabled)"/>
  <arg name="prior_y_m" default="0.0" doc="m, the turbine's tower foot in world_frame (used when prior_enabled)"/>
  <arg name="prior_radius_m" default="30.0" doc="m, a candidate farther than this from the prior is refused (used when prior_enabled)"/>
  <arg name="manager" default="turbine_matching_manager" doc="nodelet manager name"/>
  <arg name="start_manager" default="true" doc="false: load the stages into an already running manager named $(arg manager)"/>
  <arg name="ns" default="turbine_matching" doc="namespace of the pipeline's topics and parameters"/>
  <arg name="num_worker_threads" default="2" doc="manager threads (the matcher is heavy; keep >= 2)"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <group ns="$(arg ns)">
    <rosparam command="load" file="$(arg config)"/>
    <!-- every stage's status goes to the one /diagnostics of the system -->
    <remap from="diagnostics" to="/diagnostics"/>
    <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen">
      <param name="num_worker_threads" value="$(arg num_worker_threads)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="map_builder" args="load turbine_matching/MapBuilder $(arg manager)" output="screen">
      <remap from="~points_in" to="$(arg points)"/>
      <param name="world_frame" value="$(arg world_frame)"/>
      <param name="body_frame" value="$(arg body_frame)"/>
      <param name="lidar_driver" value="$(arg lidar_driver)"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="ground_filter" args="load turbine_matching/GroundFilter $(arg manager)" output="screen">
      <remap from="~cloud_in" to="map_builder/map_out"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="clusterer" args="load turbine_matching/Clusterer $(arg manager)" output="screen">
      <remap from="~cloud_in" to="ground_filter/ground_free_out"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="matcher" args="load turbine_matching/Matcher $(arg manager)" output="screen">
      <remap from="~clusters_in" to="clusterer/clusters_out"/>
      <remap from="~ground_in" to="ground_filter/ground_out"/>
      <remap from="~scans_in" to="map_builder/scans_out"/>
      <remap from="~recent_in" to="map_builder/recent_out"/>
      <param name="world_frame" value="$(arg world_frame)"/>
      <param name="turbine_frame" value="$(arg turbine_frame)"/>
      <param name="model_pcd" value="$(arg model_pcd)"/>
      <param if="$(arg prior_enabled)" name="prior/enabled" value="true"/>
      <param if="$(arg prior_enabled)" name="prior/x_m" type="double" value="$(arg prior_x_m)"/>
      <param if="$(arg prior_enabled)" name="prior/y_m" type="double" value="$(arg prior_y_m)"/>
      <param if="$(arg prior_enabled)" name="prior/radius_m" type="double" value="$(arg prior_radius_m)"/>
      <rosparam if="$(eval farm_turbine_cmd == '')" command="load" file="$(arg turbine_file)" ns="turbine"/>
      <param unless="$(eval farm_turbine_cmd == '')" name="turbine" type="yaml" command="$(arg farm_turbine_cmd)"/>
    </node>
    <!-- Rotor speed and blade azimuth (turbine_matching/RotorState on $(arg ns)/rotor_state, >= 2 Hz once the match is accepted) -->
    <node pkg="nodelet" type="nodelet" name="rotor" args="load turbine_matching/Rotor $(arg manager)" output="screen">
      <remap from="~points_in" to="map_builder/deskewed_out"/>
      <remap from="~match_in" to="matcher/match_out"/>
      <remap from="~rotor_state_out" to="rotor_state"/>
      <param name="turbine_frame" value="$(arg turbine_frame)"/>
      <rosparam if="$(eval farm_turbine_cmd == '')" command="load" file="$(arg turbine_file)" ns="turbine"/>
      <param unless="$(eval farm_turbine_cmd == '')" name="turbine" type="yaml" command="$(arg farm_turbine_cmd)"/>
    </node>
  </group>
</launch>
