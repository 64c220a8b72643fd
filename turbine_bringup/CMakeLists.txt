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
  # test/launch.
  roslaunch_add_file_check(launch IGNORE_UNSET_ARGS)
endif()
