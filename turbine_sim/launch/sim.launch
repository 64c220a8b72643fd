<launch>
  <!-- Live simulator: publishes a scenario's points, odometry TF and static TF in real time. -->
  <arg name="scenario" default="paper_os1_64"
       doc="scenario name in turbine_sim/scenarios or a path to a scenario YAML"/>
  <arg name="seed" default="-1" doc="noise seed; -1 keeps the scenario's seed"/>
  <arg name="points_topic" default="/os_cloud_node/points"
       doc="where the cloud goes: /os_cloud_node/points for os1-*, /velodyne_points for vlp16"/>
  <arg name="publish_clock" default="false"
       doc="publish /clock from the scenario start_time (then start the consumers with use_sim_time)"/>
  <arg name="use_pose_topic" default="false"
       doc="take the UAV pose from uav_pose_in (geometry_msgs/PoseStamped in world) instead of the flight"/>
  <arg name="uav_pose_topic" default="/uav/pose" doc="topic remapped to uav_pose_in"/>
  <arg name="nacelle_yaw_on_request" default="false"
       doc="the scenario's nacelle yaw (rate, total) starts when ~start_nacelle_yaw (std_srvs/Trigger) is called, not at its nacelle_yaw_start_s"/>

  <node pkg="turbine_sim" type="sim_node" name="turbine_sim" output="screen">
    <rosparam file="$(find turbine_sim)/config/sim_node.yaml" command="load"/>
    <param name="scenario" value="$(arg scenario)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="publish_clock" value="$(arg publish_clock)"/>
    <param name="use_pose_topic" value="$(arg use_pose_topic)"/>
    <param name="nacelle_yaw_on_request" value="$(arg nacelle_yaw_on_request)"/>
    <remap from="~points_out" to="$(arg points_topic)"/>
    <remap from="~uav_pose_in" to="$(arg uav_pose_topic)"/>
    <remap from="~true_pose_out" to="/sim/base_link_pose_true"/>
  </node>
</launch>
