<launch>
  <!-- The demo's UAV in the current namespace: TOPP tracker emulator (tracker/input_trajectory,
       tracker/input_pose, tracker/status, tracker/enable, tracker/reset) + multirotor model in
       gusts, odometry out. -->
  <arg name="initial_pose_topic" default="initial_pose" doc="geometry_msgs/PoseStamped: where the simulated UAV takes over"/>
  <arg name="odometry_topic" default="odometry" doc="nav_msgs/Odometry out"/>
  <arg name="publish_tf" default="false" doc="broadcast TF world -> base_link (false when the LiDAR simulator does)"/>
  <arg name="output" default="screen" doc="roslaunch output of the node"/>
  <node pkg="turbine_inspection" type="uav_sim_node" name="uav_sim" output="$(arg output)">
    <rosparam command="load" file="$(find turbine_inspection)/config/uav_sim.yaml"/>
    <param name="publish_tf" value="$(arg publish_tf)"/>
    <remap from="~initial_pose_in" to="$(arg initial_pose_topic)"/>
    <remap from="odometry" to="$(arg odometry_topic)"/>
  </node>
</launch>
