<?xml version="1.0"?>
<package format="3">
  <name>trigger_firmware</name>
  <version>0.1.0</version>
  <description>
    The camera-trigger firmware for the Arduino Mega 2560 (folder firmware/): the portable library
    lib/trigger (no Arduino include), the sketch built with arduino-mk, the simavr harness fw_sim,
    and their tests (host gtest, a bounded libFuzzer run, the real AVR ELF in simavr), registered by
    this package's CMakeLists.txt so `catkin_make run_tests` runs them. The ELF is built only for the
    tests (or by `make -C firmware`); nothing here is built by the plain workspace build.
  </description>
  <maintainer email="dev@example.org">Turbine inspection team</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>arduino-mk</exec_depend>  <!-- make -C firmware: the sketch (installed with the sources) -->
  <exec_depend>simavr</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>rosbash</test_depend>  <!-- rosrun in test/sim -->
  <test_depend>turbine_sim</test_depend>  <!-- make_rangefinder_stream: test/sim's rotor streams -->
</package>
