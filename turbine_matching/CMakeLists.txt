cmake_minimum_required(VERSION 3.0.2)
project(turbine_matching)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp nodelet pluginlib std_msgs sensor_msgs geometry_msgs visualization_msgs diagnostic_msgs
  tf2 tf2_ros tf2_eigen tf2_msgs nav_msgs pcl_conversions pcl_ros rosbag message_generation param_loader turbine_description)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search filters sample_consensus segmentation registration io)

add_message_files(FILES RotorState.msg TurbineMatch.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES turbine_matching_core
  CATKIN_DEPENDS roscpp nodelet pluginlib std_msgs sensor_msgs geometry_msgs visualization_msgs
    diagnostic_msgs tf2 tf2_ros tf2_eigen tf2_msgs nav_msgs param_loader pcl_conversions pcl_ros rosbag message_runtime
    turbine_description
  DEPENDS EIGEN3 PCL)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIR} ${PCL_INCLUDE_DIRS})
add_definitions(${PCL_DEFINITIONS})

# ---- ROS-free core (Eigen + PCL only): the whole algorithm. Heavy PCL templates live in few TUs.
add_library(turbine_matching_core
  src/cloud_layout.cpp
  src/matching.cpp
  src/odometry_tf.cpp
  src/pipeline.cpp
  src/registration.cpp
  src/rotor_estimator.cpp
  src/segmentation.cpp
  src/tower_fit.cpp
  src/turbine_model.cpp
  src/voxel_map.cpp)
target_link_libraries(turbine_matching_core ${PCL_LIBRARIES})

# ---- thin ROS shell: the four pipeline stages as nodelets (one TU: PCL/ROS templates compile slowly)
add_library(turbine_matching_nodelets src/ros/nodelets.cpp src/ros/rotor_nodelet.cpp)
target_link_libraries(turbine_matching_nodelets turbine_matching_core ${catkin_LIBRARIES} ${PCL_LIBRARIES})
add_dependencies(turbine_matching_nodelets ${PROJECT_NAME}_generate_messages_cpp)

# nav_msgs/Odometry -> TF world -> base_link (odometry as a topic)
add_executable(odometry_to_tf nodes/odometry_to_tf.cpp)
target_link_libraries(odometry_to_tf turbine_matching_core ${catkin_LIBRARIES})

# ---- tools
# Offline run of the pipeline (and the benchmark's PCL baselines) on a bag, scored against the truth
# file. The baselines' PCL templates (ICP, SAC, clustering, VoxelGrid) are in tools/baselines.cpp.
add_library(turbine_matching_baselines STATIC tools/baselines.cpp)
target_link_libraries(turbine_matching_baselines turbine_matching_core ${PCL_LIBRARIES})
add_executable(match_bag tools/match_bag.cpp)
target_link_libraries(match_bag turbine_matching_baselines turbine_matching_core ${catkin_LIBRARIES} ${PCL_LIBRARIES} yaml-cpp)
# The baseline's pcl::IterativeClosestPoint inlines Eigen::umeyama, where GCC 12 reports a known
# false -Warray-bounds inside xmmintrin.h (Eigen's unaligned packet load of a Vector3f). Only there.
set_source_files_properties(tools/baselines.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")

# Per-stage microbenchmark (not a test): each hand-written stage against its PCL equivalent.
add_executable(bench_stages tools/bench_stages.cpp)
target_link_libraries(bench_stages turbine_matching_baselines turbine_matching_core ${catkin_LIBRARIES} ${PCL_LIBRARIES} yaml-cpp)
set_source_files_properties(tools/bench_stages.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")

# Offline evaluation of the rotor estimator on a bag, scored against the truth file's rotor.
add_executable(rotor_bag tools/rotor_bag.cpp)
target_link_libraries(rotor_bag turbine_matching_core ${catkin_LIBRARIES} ${PCL_LIBRARIES} yaml-cpp)

add_executable(sample_model tools/sample_model.cpp)
target_link_libraries(sample_model turbine_matching_core ${PCL_LIBRARIES})

install(TARGETS match_bag rotor_bag bench_stages odometry_to_tf turbine_matching_core turbine_matching_nodelets sample_model
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS scripts/benchmark.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelets.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(turbine_matching_test_core test/test_core.cpp)
  target_link_libraries(turbine_matching_test_core turbine_matching_core ${PCL_LIBRARIES})

  catkin_add_gtest(test_registration test/test_registration.cpp)
  target_link_libraries(test_registration turbine_matching_core ${PCL_LIBRARIES})

  catkin_add_gtest(test_cloud_layout test/test_cloud_layout.cpp)
  target_link_libraries(test_cloud_layout turbine_matching_core ${PCL_LIBRARIES})

  catkin_add_gtest(test_rotor_estimator test/test_rotor_estimator.cpp)
  target_link_libraries(test_rotor_estimator turbine_matching_core ${PCL_LIBRARIES})

  catkin_add_gtest(test_turbine_model test/test_turbine_model.cpp)
  target_link_libraries(test_turbine_model turbine_matching_core ${PCL_LIBRARIES})

  catkin_add_gtest(test_map_pairing test/test_map_pairing.cpp)
  target_link_libraries(test_map_pairing ${PCL_LIBRARIES})

  # launch/*.launch at the repository root: roslaunch's loader (roslaunch_add_file_check fails on
  # files outside a package with Debian's roslaunch-check)
  catkin_run_tests_target("pytest" "launch_files" "pytest-launch_files.xml"
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test/launch --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-launch_files.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test/launch)

  # the rostests' bag cache (test/sim_bags.py): a bag another simulator build made is never reused
  catkin_run_tests_target("pytest" "fixtures" "pytest-fixtures.xml"
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test/fixtures --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-fixtures.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test/fixtures)

  # rostests: simulator bags (made on the fly by turbine_sim's make_bag) through launch/matching.launch
  find_package(rostest REQUIRED)
  # rotor:=true: the same play also scores the rotor state (issue 15) against the simulator's rotor
  foreach(_scenario paper_os1_64 stopped_rotor)
    add_rostest(test/rostest/matching_bag.test ARGS scenario:=${_scenario} rotor:=true)
  endforeach()
  foreach(_scenario off_axis_60 clutter_mast drift)
    add_rostest(test/rostest/matching_bag.test ARGS scenario:=${_scenario})
  endforeach()
  add_rostest(test/rostest/matching_bag.test ARGS scenario:=vlp16 points:=/velodyne_points rotor:=true)
  add_rostest(test/rostest/matching_bag.test ARGS scenario:=paper_os1_64 mode:=loop)
  # the nacelle yaws 20 deg at 1.5 deg/s during the flight: every TF scored at its own stamp
  add_rostest(test/rostest/matching_bag.test ARGS scenario:=yaw_20deg)
  add_rostest(test/rostest/bad_input.test)
  # a wrong lock forced by a fixture (decoy first, then the real turbine): LOST, TF withdrawn,
  # re-acquired on the turbine (issue 12)
  add_rostest(test/rostest/wrong_lock.test)
  # the matcher's fault rows (docs/fault_matrix.md): LiDAR / odometry stop, bad clouds, typos
  add_rostest(test/rostest/faults.test)
  # de-skew per LiDAR driver profile (turning UAV, side by side with the still one and without
  # de-skew), and drone.launch with namespaced frames and nav_msgs/Odometry input
  add_rostest(test/rostest/deskew_profile.test ARGS driver:=ouster_example1 points:=/os1_node/points)
  add_rostest(test/rostest/deskew_profile.test ARGS driver:=ouster_example2 points:=/os_cloud_node/points)
  add_rostest(test/rostest/deskew_profile.test ARGS driver:=ouster_ros points:=/ouster/points)
  add_rostest(test/rostest/deskew_profile.test ARGS driver:=velodyne points:=/velodyne_points)
  add_rostest(test/rostest/deskew_profile.test ARGS driver:=livox_ros_driver2 points:=/livox/lidar)
  add_rostest(test/rostest/drone_ns.test)
  add_rostest(test/rostest/bad_layout.test)
  catkin_add_gtest(test_odometry_tf test/test_odometry_tf.cpp)
  target_link_libraries(test_odometry_tf turbine_matching_core)
  # RVIZ with rviz/inspection.rviz under Xvfb on the paper bag: model (yellow) and match (red) overlap
  add_rostest(test/rviz/rviz_screenshot.test)
  # screenshot check core + launch/replay.launch and rviz/inspection.rviz loader checks
  catkin_run_tests_target("pytest" "rviz" "pytest-rviz.xml"
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test/rviz --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-rviz.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test/rviz)
  catkin_install_python(PROGRAMS test/rostest/check_match.py test/rostest/check_bad_input.py test/rostest/check_faults.py test/rostest/check_deskew.py test/rostest/check_drone_ns.py test/rostest/check_bad_layout.py test/rviz/rviz_screenshot.py
    DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
