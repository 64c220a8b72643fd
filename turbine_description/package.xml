<?xml version="1.0"?>
<package format="3">
  <name>turbine_description</name>
  <version>0.1.0</version>
  <description>
    The turbine contract of docs/CONTRACTS.md sections 1-2, defined once: one YAML schema of the
    dimensions (names, units, defaults, ranges, rules), a header-only C++ library and a Python module
    tested against it and against each other, the derived geometry (hub, rotor axis, tower top,
    nacelle box, disc, ray-disc intersection), one validator with one set of messages, and the
    default turbine files (the paper's 45 m hub / 30 m rotor).
  </description>
  <maintainer email="dev@example.org">Turbine inspection team</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
