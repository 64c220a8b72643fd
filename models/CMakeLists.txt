cmake_minimum_required(VERSION 3.0.2)
project(turbine_models)

# The turbine model: Blender script, make_model.sh and the committed default model. No code is
# built here; the PCD is sampled by turbine_matching's sample_model.
find_package(catkin REQUIRED)
catkin_package()

install(FILES pometeno_brdo.obj pometeno_brdo.pcd pometeno_brdo.png README.md
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# `rosrun turbine_models make_model.sh OUT ...` (it finds the generator beside itself)
install(PROGRAMS make_model.sh generate_turbine_model.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # The generator (with Blender), make_model.sh, sample_model on the OBJ, the committed OBJ and PCD.
  catkin_run_tests_target("pytest" "models" "pytest-models.xml"
    COMMAND "/usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-models.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    DEPENDENCIES sample_model)
endif()
