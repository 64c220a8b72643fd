<?xml version="1.0"?>
<package format="3">
  <name>param_loader</name>
  <version>0.1.0</version>
  <description>
    The one strict parameter loader of the stack (docs/CONTRACTS.md 8.1), a C++ header and a Python
    module with the same rules: a required key that is missing, a wrong type, a value out of range or
    a key nobody reads refuses to start, naming the key and the value. Defaults live in YAML only.
  </description>
  <maintainer email="dev@example.org">Turbine inspection team</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>
  <depend>roscpp</depend>
  <depend>xmlrpcpp</depend>
  <exec_depend>rospy</exec_depend>
  <!-- StrictLoader.turbine(): the one dimensions type and validator -->
  <exec_depend>turbine_description</exec_depend>
  <!-- param_loader.sim_clock, the time-jump tests' /clock + /tf fixture -->
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
