<launch>
  <!-- `roslaunch turbine_inspection drone.launch ...`: the repository's launch/drone.launch (the
       real flight) from the package; see that file for every argument. -->
  <arg name="ns" default="uav" doc="the UAV's namespace (e.g. red); topics are relative to it"/>
  <arg name="tracker" default="topp" doc="topp (LARICS TOPP tracker) or pose (tracker/input_pose)"/>
  <arg name="lidar" default="ouster" doc="ouster or velodyne (chooses the points topic)"/>
  <arg name="port" default="/dev/ttyACM0" doc="serial device of the trigger board"/>
  <arg name="image_topic" default="/camera/image_raw" doc="camera images for the tagger"/>
  <arg name="output" default="$(env HOME)/inspection" doc="output directory: trajectory CSVs, images"/>
  <arg name="rviz" default="false" doc="start RVIZ with rviz/inspection.rviz"/>
  <include file="$(find turbine_inspection)/../launch/drone.launch" pass_all_args="true"/>
</launch>
