<?xml version="1.0"?>
<package format="3">
  <name>trajectory_gen</name>
  <version>0.1.0</version>
  <description>
    Inspection trajectory around a wind turbine whose rotor keeps turning, relative to the turbine
    TF: stations on the front and back faces at three levels, a 180 deg turn around the blade tip,
    trapezoidal time parametrization with dwell at stations, and a fine-sampled safety check that
    refuses any trajectory closer than the safe distance to rotor, tower, nacelle or ground.
    ROS-free Python core + CLI (CSV) + a thin rospy node.
  </description>
  <maintainer email="dev@example.org">Turbine inspection team</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>turbine_description</exec_depend>
  <exec_depend>param_loader</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>param_loader</exec_depend>
  <!-- trajectory_node also imports turbine_matching's TurbineMatch message (the guard of the
       turbine TF). It is not declared here: turbine_matching test_depends on this package (its
       RVIZ test runs trajectory.launch) and catkin refuses the cycle. Every launch of the node
       starts with turbine_matching in the workspace (turbine_inspection depends on both). -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
