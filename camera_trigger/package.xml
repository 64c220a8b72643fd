<?xml version="1.0"?>
<package format="3">
  <name>camera_trigger</name>
  <version>0.1.0</version>
  <description>
    ROS side of the laser-to-shutter loop: a termios serial bridge to the trigger board (Shot messages
    stamped in ROS time, distance window and arming from the UAV pose and the turbine TF, reconnect),
    and an image tagger that pairs shots with camera images and writes metadata sidecars.
  </description>
  <maintainer email="dev@example.org">Turbine inspection team</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>turbine_description</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_msgs</depend>
  <depend>param_loader</depend>
  <depend>turbine_matching</depend>  <!-- TurbineMatch (the guard of the turbine TF) -->
  <depend>eigen</depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>cv_bridge</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pyproj</exec_depend>  <!-- geotag.py: world ENU <-> WGS 84 -->
  <exec_depend>python3-gi</exec_depend>  <!-- geotag.py: GExiv2 (Debian gir1.2-gexiv2-0.10, scripts/install_deps.sh) -->

  <test_depend>rostest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>rosbash</test_depend>
  <test_depend>trajectory_gen</test_depend>
  <test_depend>trigger_firmware</test_depend>  <!-- the ELF + fw_sim and fw_pty_host of the bridge rostests -->
  <test_depend>turbine_sim</test_depend>  <!-- make_rangefinder_stream: bridge_seed rostest -->  <!-- matcher_fixture.py, static_tf_publisher.py -->
</package>
