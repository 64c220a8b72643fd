cmake_minimum_required(VERSION 3.0.2)
project(trajectory_gen)

# Pure Python package: the ROS-free core module (src/trajectory_gen), a CLI and a rospy node.
find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS scripts/generate_trajectory scripts/benchmark_safety_check
  nodes/trajectory_node
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)
  # Core tests (pytest, no ROS needed).
  catkin_run_tests_target("pytest" "core" "pytest-core.xml"
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-core.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test)
  # The node against the core, the regenerate service and a TF move (own roscore).
  add_rostest(test/rostest/trajectory_node.test)
  # The node under simulated time jumping back (bag loop) and forward.
  add_rostest(test/rostest/time_jump.test)
  roslaunch_add_file_check(launch)
endif()
