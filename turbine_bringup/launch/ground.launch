<launch>
  <!-- The ground station, on a laptop on the drone's ROS master (see turbine_inspection's README:
       ROS_MASTER_URI=http://DRONE:11311, ROS_IP=<laptop's IP> on both ends): RVIZ showing the
       accepted turbine model, the plan, the executive's current leg, the UAV's odometry and the
       shots, in the UAV's namespace; no raw cloud and no map cross the link by default.
       Operator commands (the executive's services, std_srvs/Trigger):
         rosrun turbine_inspection inspection_operator pause (resume, abort, state) with the option
         executive set to /NS/executive
         (or rosservice call /NS/executive/pause "{}")
         roslaunch launch/ground.launch ns:=red -->
  <arg name="ns" default="uav" doc="the UAV's namespace (as drone.launch ns); use / for the demo (root namespace)"/>
  <arg name="odometry" default="mavros/global_position/local" doc="the UAV's nav_msgs/Odometry, relative to ns (the demo: /odometry)"/>
  <arg name="rviz_config" default="$(find turbine_inspection)/config/ground.rviz" doc="RVIZ config; rviz/inspection.rviz adds the map and clusters (heavy: not over a radio link)"/>
  <arg name="state_echo" default="true" doc="also print the executive's state transitions in this terminal"/>
  <group ns="$(arg ns)">
    <node pkg="rviz" type="rviz" name="ground_rviz" args="-d $(arg rviz_config)">
      <remap from="odometry" to="$(arg odometry)"/>
    </node>
    <node if="$(arg state_echo)" pkg="rostopic" type="rostopic" name="executive_state_echo"
          args="echo executive/state_text" output="screen"/>
  </group>
</launch>
