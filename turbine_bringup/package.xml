<?xml version="1.0"?>
<package format="3">
  <name>turbine_bringup</name>
  <version>0.1.0</version>
  <description>
    The system's launch files (launch/: matching, demo, drone, ground, replay) and RVIZ
    configuration (rviz/inspection.rviz), found with $(find turbine_bringup) and
    `roslaunch turbine_bringup demo.launch`, installed into share/turbine_bringup/. The repository
    root's launch/ and rviz/ are links to these folders. No code.
  </description>
  <maintainer email="dev@example.org">Turbine inspection team</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <!-- everything the launch files start or $(find) (roslaunch-check checks this list) -->
  <exec_depend>camera_trigger</exec_depend>
  <exec_depend>nodelet</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rostopic</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>trajectory_gen</exec_depend>
  <exec_depend>trigger_firmware</exec_depend>
  <exec_depend>turbine_description</exec_depend>
  <exec_depend>turbine_inspection</exec_depend>
  <exec_depend>turbine_matching</exec_depend>
  <exec_depend>turbine_sim</exec_depend>
  <test_depend>roslaunch</test_depend>
</package>
