<?xml version="1.0"?>
<package format="3">
  <name>turbine_matching</name>
  <version>0.1.0</version>
  <description>
    Real-time PCL nodelet pipeline that finds a wind turbine with a rotating rotor in a LiDAR stream:
    registration into a bounded voxel map, RANSAC ground removal, Euclidean clustering and 4-DoF
    (x, y, z, yaw) ICP against a tower + disc model. Publishes the accepted match as TF world -> turbine.
  </description>
  <maintainer email="dev@example.org">Turbine inspection team</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>param_loader</depend>
  <depend>turbine_description</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>yaml-cpp</depend>
  <depend>pcl_conversions</depend>
  <depend>pcl_ros</depend>
  <depend>rosbag</depend>
  <depend>eigen</depend>
  <depend>libpcl-all-dev</depend>

  <exec_depend>rostopic</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosbag</test_depend>
  <test_depend>turbine_sim</test_depend>
  <test_depend>tf2_msgs</test_depend>
  <test_depend>rosgraph</test_depend>
  <test_depend>rviz</test_depend>
  <test_depend>trajectory_gen</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-yaml</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelets.xml"/>
  </export>
</package>
