cmake_minimum_required(VERSION 3.0.2)
project(turbine_sim)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  geometry_msgs nav_msgs param_loader rosbag roscpp rosgraph_msgs roslib sensor_msgs std_msgs std_srvs
  tf2_eigen tf2_msgs tf2_ros)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  CATKIN_DEPENDS geometry_msgs nav_msgs param_loader rosbag roscpp rosgraph_msgs roslib sensor_msgs std_msgs std_srvs tf2_eigen tf2_msgs tf2_ros
  DEPENDS EIGEN3)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIR})
set(_source_dir_definition TURBINE_SIM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# ---- ROS-free core (Eigen + yaml-cpp): world, ray caster, LiDAR, flight, odometry, range finder.
add_library(${PROJECT_NAME}_core
  src/flight.cpp
  src/lidar.cpp
  src/rangefinder.cpp
  src/scenario.cpp
  src/simulation.cpp
  src/world.cpp)
target_link_libraries(${PROJECT_NAME}_core ${YAML_CPP_LIBRARIES})

# ---- thin shells. Target names carry the package prefix (one CMake namespace per workspace);
# the files keep the short names that rosrun uses.
add_executable(${PROJECT_NAME}_make_bag tools/make_bag.cpp)
target_link_libraries(${PROJECT_NAME}_make_bag ${PROJECT_NAME}_core ${catkin_LIBRARIES}
  ${YAML_CPP_LIBRARIES})

add_executable(${PROJECT_NAME}_make_rangefinder_stream tools/make_rangefinder_stream.cpp)
target_link_libraries(${PROJECT_NAME}_make_rangefinder_stream ${PROJECT_NAME}_core
  ${catkin_LIBRARIES})

add_executable(${PROJECT_NAME}_sim_node src/sim_node.cpp)
target_link_libraries(${PROJECT_NAME}_sim_node ${PROJECT_NAME}_core ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_sim_node ${catkin_EXPORTED_TARGETS})

# Benchmark (prints figures; not a test).
add_executable(${PROJECT_NAME}_bench_scan tools/bench_scan.cpp)
target_link_libraries(${PROJECT_NAME}_bench_scan ${PROJECT_NAME}_core)  # strict_cli.h: header only

foreach(_tool make_bag make_rangefinder_stream sim_node bench_scan)
  set_target_properties(${PROJECT_NAME}_${_tool} PROPERTIES OUTPUT_NAME ${_tool})
  target_compile_definitions(${PROJECT_NAME}_${_tool} PRIVATE ${_source_dir_definition})
endforeach()

catkin_install_python(PROGRAMS scripts/bag_tools.py scripts/render_bag.py test/ros/check_sim_node.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(TARGETS ${PROJECT_NAME}_bench_scan ${PROJECT_NAME}_core ${PROJECT_NAME}_make_bag
  ${PROJECT_NAME}_make_rangefinder_stream ${PROJECT_NAME}_sim_node
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch scenarios DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  find_package(rostest REQUIRED)
  roslaunch_add_file_check(launch)
  add_rostest(test/sim_node.test DEPENDENCIES ${PROJECT_NAME}_sim_node)
  add_rostest(test/sim_node_pose.test DEPENDENCIES ${PROJECT_NAME}_sim_node)
  add_rostest(test/sim_node_params.test DEPENDENCIES ${PROJECT_NAME}_sim_node)

  catkin_add_gtest(test_${PROJECT_NAME}_core
    test/test_geometry.cpp
    test/test_main.cpp
    test/test_odometry.cpp
    test/test_rangefinder.cpp
    test/test_scan.cpp
    test/test_scenario.cpp)
  target_compile_definitions(test_${PROJECT_NAME}_core PRIVATE ${_source_dir_definition})
  target_link_libraries(test_${PROJECT_NAME}_core ${PROJECT_NAME}_core)

  set(_bag_xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-make_bag.xml)
  catkin_run_tests_target("pytest" "make_bag" "pytest-make_bag.xml"
    COMMAND "/usr/bin/env TURBINE_SIM_BIN_DIR=${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION} /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test --junitxml=${_bag_xml}"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test
    DEPENDENCIES ${PROJECT_NAME}_make_bag ${PROJECT_NAME}_make_rangefinder_stream)
endif()
