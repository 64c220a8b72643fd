<launch>
  <!-- roslaunch-check's view of launch/drone.launch: drone.launch refuses to load without the world
       frame's origin for the images (georeference:= or geo_source:=fix), and roslaunch-check passes
       no arguments, so it checks drone.launch through this include with an example origin. -->
  <include file="$(find turbine_bringup)/launch/drone.launch">
    <arg name="georeference" value="43.6110 16.4790 700.0 0.0"/>
  </include>
</launch>
