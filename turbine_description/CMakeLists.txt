cmake_minimum_required(VERSION 3.0.2)
project(turbine_description)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED)
find_package(Eigen3 REQUIRED)
catkin_python_setup()

# Header-only C++ (dimensions.h: standard library; geometry.h: Eigen); the Python module is
# installed by catkin_python_setup; the schema and the turbine files are installed under share/.
catkin_package(INCLUDE_DIRS include DEPENDS EIGEN3)

include_directories(include ${EIGEN3_INCLUDE_DIR})

# check_dimensions: the C++ validator / ray-disc intersection on the command line (used by the
# Python tests to compare both languages, and by anyone checking a turbine file).
add_executable(${PROJECT_NAME}_check_dimensions tools/check_dimensions.cpp)
set_target_properties(${PROJECT_NAME}_check_dimensions PROPERTIES OUTPUT_NAME check_dimensions)

install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(TARGETS ${PROJECT_NAME}_check_dimensions
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(yaml-cpp REQUIRED)
  catkin_add_gtest(${PROJECT_NAME}_test_dimensions test/test_dimensions.cpp)
  target_link_libraries(${PROJECT_NAME}_test_dimensions ${YAML_CPP_LIBRARIES})
  target_compile_definitions(${PROJECT_NAME}_test_dimensions PRIVATE
    TURBINE_DESCRIPTION_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  # The Python tests also run check_dimensions: make sure it is built first.
  catkin_run_tests_target("pytest" "dimensions" "pytest-dimensions.xml"
    COMMAND "/usr/bin/env TURBINE_DESCRIPTION_BIN_DIR=${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION} /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-dimensions.xml"
    DEPENDENCIES ${PROJECT_NAME}_check_dimensions
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endif()
