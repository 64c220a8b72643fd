<launch>
  <!-- `roslaunch turbine_inspection demo.launch output:=DIR`: the repository's launch/demo.launch
       (the simulated mission) from the package, so that it is found by package name and checked by
       roslaunch_add_file_check with everything it includes. -->
  <arg name="output" default="/tmp/turbine_demo" doc="output directory of the report, images and trajectory"/>
  <arg name="rviz" default="false" doc="start RVIZ with rviz/inspection.rviz"/>
  <arg name="max_stations" default="0" doc="0 = every station; N = only the first N"/>
  <arg name="tracker" default="topp" doc="executive's tracker adapter: topp or pose"/>
  <include file="$(find turbine_inspection)/../launch/demo.launch" pass_all_args="true"/>
</launch>
