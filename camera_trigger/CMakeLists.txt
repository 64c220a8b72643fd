cmake_minimum_required(VERSION 3.0.2)
project(camera_trigger)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs geometry_msgs message_generation param_loader roscpp sensor_msgs std_msgs
  std_srvs tf2 tf2_eigen tf2_msgs tf2_ros turbine_description turbine_matching)
find_package(Eigen3 REQUIRED)

catkin_python_setup()

add_message_files(FILES Shot.msg)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES camera_trigger_core
  CATKIN_DEPENDS diagnostic_msgs geometry_msgs message_runtime param_loader roscpp sensor_msgs
    std_msgs std_srvs tf2 tf2_eigen tf2_msgs tf2_ros turbine_description turbine_matching
  DEPENDS EIGEN3)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIR})

# ---- ROS-free core (C++17 + Eigen + POSIX termios): protocol, clock mapping, geometry, policy.
add_library(camera_trigger_core
  src/arming_policy.cpp
  src/blade_window.cpp
  src/board_session.cpp
  src/clock_mapping.cpp
  src/line_protocol.cpp
  src/seed_planner.cpp
  src/serial_port.cpp
  src/turbine_guard.cpp)

# ---- nodes (thin shells)
# Target names carry the package name (one CMake project for the whole workspace); the
# executables keep their short names for rosrun.
add_executable(${PROJECT_NAME}_trigger_bridge src/trigger_bridge_node.cpp)
set_target_properties(${PROJECT_NAME}_trigger_bridge PROPERTIES OUTPUT_NAME trigger_bridge)
target_link_libraries(${PROJECT_NAME}_trigger_bridge camera_trigger_core ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_trigger_bridge ${${PROJECT_NAME}_EXPORTED_TARGETS}
  ${catkin_EXPORTED_TARGETS})

# ---- benchmark (prints figures; not a test)
add_executable(${PROJECT_NAME}_clock_benchmark tools/clock_benchmark.cpp)
set_target_properties(${PROJECT_NAME}_clock_benchmark PROPERTIES OUTPUT_NAME clock_benchmark)
target_link_libraries(${PROJECT_NAME}_clock_benchmark camera_trigger_core)

catkin_install_python(PROGRAMS nodes/image_tagger
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(TARGETS camera_trigger_core ${PROJECT_NAME}_clock_benchmark ${PROJECT_NAME}_trigger_bridge
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)

  # Unit tests link the core alone.
  catkin_add_gtest(${PROJECT_NAME}_test_core
    test/gtest_main.cpp test/test_arming_policy.cpp test/test_blade_window.cpp
    test/test_board_session.cpp
    test/test_clock_mapping.cpp test/test_line_protocol.cpp test/test_seed_planner.cpp
    test/test_turbine_guard.cpp)
  target_link_libraries(${PROJECT_NAME}_test_core camera_trigger_core)

  roslaunch_add_file_check(launch)

  # The tagger's ROS-free core.
  catkin_run_tests_target("pytest" "tagging" "pytest-tagging.xml"
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test/tagger --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-tagging.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test/tagger)
  # Both nodes refuse bad parameters.
  add_rostest(test/params/bad_params.test DEPENDENCIES ${PROJECT_NAME}_trigger_bridge)
  # The turbine-TF guard on the running bridge (fake board): stale, unaccepted, second publisher.
  add_rostest(test/guard/bridge_guard.test DEPENDENCIES ${PROJECT_NAME}_trigger_bridge)
  # The tagger node on synthetic images.
  add_rostest(test/tagger/tagger.test DEPENDENCIES ${PROJECT_NAME}_generate_messages_py)
  # The tagger under simulated time jumping back (bag loop) and forward, and a malformed image.
  add_rostest(test/tagger/time_jump.test DEPENDENCIES ${PROJECT_NAME}_generate_messages_py)
  # fault "disk full for the tagger": a tmpfs on its output folder (needs mount; skipped without)
  add_rostest(test/tagger/disk_full.test DEPENDENCIES ${PROJECT_NAME}_generate_messages_py)

  # The bridge against the real firmware in simavr through a pty: the ELF and fw_sim are built by
  # the trigger_firmware package (firmware/, a test_depend, so configured before this one) into
  # TRIGGER_FIRMWARE_BUILD_DIR (only when the tests are built).
  set(_fw_build ${TRIGGER_FIRMWARE_BUILD_DIR})
  set(_fw_target firmware_sim_build)
  add_rostest(test/bridge/bridge_board.test ARGS board:=fw_sim fw_sim:=${_fw_build}/fw_sim
    elf:=${_fw_build}/camera_trigger.elf
    DEPENDENCIES ${PROJECT_NAME}_trigger_bridge ${_fw_target})
  # The same test against fake_board.py, which always runs in real time: the stamps' accuracy is
  # checked to 20 ms here even when a loaded machine slows fw_sim down.
  add_rostest(test/bridge/bridge_board.test ARGS board:=fake DEPENDENCIES ${PROJECT_NAME}_trigger_bridge)
  # Seeded prediction: the bridge seeds the firmware (its library in real time on a pty) from
  # RotorState, and falls back to reactive when the rotor state goes invalid or the board drops it.
  add_rostest(test/bridge/bridge_seed.test ARGS fw_pty_host:=${TRIGGER_FIRMWARE_BUILD_DIR}/fw_pty_host
    DEPENDENCIES ${PROJECT_NAME}_trigger_bridge firmware_test_pty_host)
  # Fault matrix rows of the trigger link: unplug / replug, board reset, bridge restart, crash.
  add_rostest(test/bridge/faults.test DEPENDENCIES ${PROJECT_NAME}_trigger_bridge)
endif()
