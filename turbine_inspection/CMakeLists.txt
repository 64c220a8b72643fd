cmake_minimum_required(VERSION 3.0.2)
project(turbine_inspection)

# The ROS-free mission core (Python, src/turbine_inspection), a rospy node, and fw_host: the
# firmware's portable library (firmware/lib/trigger of package trigger_firmware, which exports no
# library) built for the host as the mission's fallback when simavr or the AVR ELF is missing.
find_package(catkin REQUIRED COMPONENTS geometry_msgs message_generation param_loader std_msgs)
catkin_python_setup()
# The executive's state message (~state): code + name + reason + station progress.
add_message_files(FILES ExecutiveState.msg StationReport.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)
catkin_package(CATKIN_DEPENDS geometry_msgs message_runtime std_msgs)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(FW_LIB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../firmware/lib/trigger)
#catkin_lint: ignore_once external_file
add_executable(${PROJECT_NAME}_fw_host tools/fw_host.cpp
  ${FW_LIB_DIR}/command.cpp ${FW_LIB_DIR}/controller.cpp ${FW_LIB_DIR}/detector.cpp
  ${FW_LIB_DIR}/frame_parser.cpp ${FW_LIB_DIR}/line_io.cpp ${FW_LIB_DIR}/period_estimator.cpp
  ${FW_LIB_DIR}/shutter.cpp)
#catkin_lint: ignore_once external_directory
target_include_directories(${PROJECT_NAME}_fw_host PRIVATE ${FW_LIB_DIR} ${catkin_INCLUDE_DIRS})
target_compile_options(${PROJECT_NAME}_fw_host PRIVATE -Wall -Wextra)
set_target_properties(${PROJECT_NAME}_fw_host PROPERTIES OUTPUT_NAME fw_host)
install(TARGETS ${PROJECT_NAME}_fw_host RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

catkin_install_python(PROGRAMS nodes/mission_node nodes/executive_node nodes/uav_sim_node
  nodes/inspection_operator scripts/farm_turbine
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # The real ELF and its simavr harness for the tests: built by the trigger_firmware package
  # (firmware/, a test_depend, so configured before this one) into TRIGGER_FIRMWARE_BUILD_DIR.
  set(TI_FW_BUILD_DIR ${TRIGGER_FIRMWARE_BUILD_DIR})
  # Core tests (pytest, no roscore): camera projection, coverage, report, station geometry,
  # the range finder + firmware at one station.
  catkin_run_tests_target("pytest" "turbine_inspection_core" "pytest-turbine_inspection_core.xml"
    COMMAND "${CMAKE_COMMAND} -E env TI_FW_BUILD_DIR=${TI_FW_BUILD_DIR} /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test/core --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-turbine_inspection_core.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test/core
    DEPENDENCIES ${PROJECT_NAME}_fw_host firmware_sim_build)
  # The demo itself, short variant (own roscore on a free port): report.json checked.
  catkin_run_tests_target("pytest" "turbine_inspection_demo" "pytest-turbine_inspection_demo.xml"
    COMMAND "${CMAKE_COMMAND} -E env TI_FW_BUILD_DIR=${TI_FW_BUILD_DIR} /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test/demo --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-turbine_inspection_demo.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test/demo
    DEPENDENCIES ${PROJECT_NAME}_fw_host firmware_sim_build)
  # Launch files: launch/demo.launch and launch/drone.launch at the repository root (package
  # turbine_bringup, which runs roslaunch-check on them): test/launch runs roslaunch's own loader on
  # them with the argument combinations that change what is included (args, includes, $(find),
  # $(eval)), checks every node's executable exists, the arg docs and the wiring.
  # The executive running against the TOPP tracker emulator, the test as matcher and trigger:
  # re-plan mid-inspection, pause/resume, abort, no leg without an accepted fresh match.
  find_package(rostest REQUIRED)
  foreach(case replan pause abort gating timejump)
    add_rostest(test/executive/executive_${case}.test
      DEPENDENCIES ${PROJECT_NAME}_generate_messages_py)
  endforeach()
  # The LiDAR cut in the live simulator: TF world -> turbine gone within max_scan_gap_s + 1 s,
  # trajectory_gen's node holding (issue 12 Done-when).
  add_rostest(test/faults/lidar_cut.test)
  catkin_run_tests_target("pytest" "turbine_inspection_launch" "pytest-turbine_inspection_launch.xml"
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test/launch --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-turbine_inspection_launch.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test/launch)
endif()
