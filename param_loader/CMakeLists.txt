cmake_minimum_required(VERSION 3.0.2)
project(param_loader)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp xmlrpcpp)
catkin_python_setup()

# Header-only C++ loader; the Python module is installed by catkin_python_setup.
catkin_package(INCLUDE_DIRS include CATKIN_DEPENDS roscpp xmlrpcpp)

include_directories(include ${catkin_INCLUDE_DIRS})

install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # The rules are tested on a parameter tree built in memory: no master needed.
  catkin_add_gtest(${PROJECT_NAME}_test_strict_loader test/test_strict_loader.cpp)
  target_link_libraries(${PROJECT_NAME}_test_strict_loader ${catkin_LIBRARIES})
  # Strict command-line parsing for the C++ tools (header only, no ROS).
  catkin_add_gtest(${PROJECT_NAME}_test_strict_cli test/test_strict_cli.cpp)
  catkin_run_tests_target("pytest" "param_loader" "pytest-param_loader.xml"
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-param_loader.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endif()
