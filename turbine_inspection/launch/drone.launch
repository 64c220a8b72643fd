<launch>
  <!-- `roslaunch turbine_inspection drone.launch ...`: the repository's launch/drone.launch (the
       real flight) from the package; see that file for every argument. -->
  <arg name="lidar_driver" default="auto" doc="LiDAR driver profile (chooses the point times and the points topic): auto | velodyne | ouster_example1 | ouster_example2 | ouster_ros | livox_ros_driver2"/>
  <arg name="port" default="/dev/ttyACM0" doc="serial device of the trigger board"/>
  <arg name="image_topic" default="/camera/image_raw" doc="camera images for the tagger"/>
  <arg name="output" default="$(env HOME)/inspection" doc="output directory: trajectory CSVs, images"/>
  <arg name="rviz" default="false" doc="start RVIZ with rviz/inspection.rviz"/>
  <include file="$(find turbine_inspection)/../launch/drone.launch" pass_all_args="true"/>
</launch>
