cmake_minimum_required(VERSION 3.0.2)
project(turbine_bringup)

# The system's launch files and RVIZ configuration: $(find turbine_bringup)/launch/... in the
# devel space, share/turbine_bringup/ once installed. The repository root's launch/ and rviz/ are
# links to this package's folders (the first thing a reader sees; roslaunch launch/demo.launch).
find_package(catkin REQUIRED)
catkin_package()

install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
  FILES_MATCHING PATTERN "*.rviz")

if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  # roslaunch-check on every launch file: XML, includes, $(find), every node's executable and this
  # package.xml's dependencies. IGNORE_UNSET_ARGS: replay.launch's bag:= has no default on purpose;
  # the argument combinations are loaded with values by turbine_matching's and turbine_inspection's
  # test/launch. drone.launch stops without the images' georeference (or geo_source:=fix), so it is
  # checked through test/drone_check.launch, which gives it one.
  file(GLOB _launch_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} launch/*.launch)
  list(REMOVE_ITEM _launch_files launch/drone.launch)
  foreach(f ${_launch_files})
    roslaunch_add_file_check(${f} IGNORE_UNSET_ARGS)
  endforeach()
  roslaunch_add_file_check(test/drone_check.launch)
endif()
