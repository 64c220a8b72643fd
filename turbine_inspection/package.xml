<?xml version="1.0"?>
<package format="3">
  <name>turbine_inspection</name>
  <version>0.1.0</version>
  <description>
    The inspection mission end to end: the simulated demo (live simulator climb, matching lock-on,
    trajectory from the accepted TF, a simulated UAV flying it, the range finder at every station
    through the real trigger firmware in simavr, rendered gimbal-camera stills, tagged images and a
    report with match error, clearance, shots and blade coverage) and the real-flight bringup
    (launch/drone.launch at the repository root). ROS-free Python core + a thin rospy node.
  </description>
  <maintainer email="dev@example.org">Turbine inspection team</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend>python3-setuptools</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>std_msgs</depend>
  <exec_depend>std_srvs</exec_depend>
  <depend>param_loader</depend>
  <exec_depend>turbine_description</exec_depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosnode</exec_depend>
  <exec_depend>roslib</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <depend>geometry_msgs</depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>turbine_sim</exec_depend>
  <exec_depend>turbine_matching</exec_depend>
  <exec_depend>trajectory_gen</exec_depend>
  <exec_depend>camera_trigger</exec_depend>
  <exec_depend>nodelet</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>simavr</exec_depend>

  <test_depend>roslaunch</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
