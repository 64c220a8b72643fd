<?xml version="1.0"?>
<package format="3">
  <name>turbine_sim</name>
  <version>0.1.0</version>
  <description>
    Simulator of a wind turbine with a turning rotor, a spinning LiDAR (Ouster OS1-64/OS1-32,
    Velodyne VLP-16, per-column firing times) carried by a climbing UAV with drifting odometry,
    and a gimbal laser range finder (Benewake 9-byte stream). Writes deterministic bag fixtures
    with a ground-truth YAML, and publishes the same world live.
  </description>
  <maintainer email="dev@example.org">Turbine inspection team</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>param_loader</depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>rosbag</depend>
  <depend>sensor_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>rosgraph_msgs</depend>
  <depend>std_msgs</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>

  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rosbag</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
