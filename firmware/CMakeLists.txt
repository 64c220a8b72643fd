# trigger_firmware (folder firmware/): the Arduino Mega 2560 trigger firmware and its tests.
# The sketch is built by arduino-mk (`make -C firmware`, see Makefile and README.md), not by CMake;
# this file registers the tests, all run by `catkin_make run_tests`:
#   firmware_trigger_test   gtest of the portable library (lib/trigger) compiled for the host
#   fuzz / firmware_fuzz    a bounded libFuzzer run of the frame parser and the controller (clang)
#   pytest / firmware_sim   the real AVR ELF in simavr (fw_sim): pin-8 pulses and UART0 events
# and provides, for other packages' tests (camera_trigger's bridge rostests, turbine_inspection's
# core and demo tests), the targets firmware_sim_build (ELF + fw_sim) and firmware_test_pty_host
# (the library in real time on a pty), built into TRIGGER_FIRMWARE_BUILD_DIR. Those packages
# test_depend on this one, so catkin configures it first.
# Needs: gtest (catkin), clang++ with libFuzzer (clang, libclang-rt-14-dev), arduino-mk +
# arduino-core-avr + gcc-avr, libsimavr-dev + libelf-dev, python3-pytest.
cmake_minimum_required(VERSION 3.0.2)
project(trigger_firmware)

find_package(catkin REQUIRED)
catkin_package()

set(FIRMWARE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(FW_LIB_DIR ${FIRMWARE_DIR}/lib/trigger)
set(FW_LIB_SOURCES
  ${FW_LIB_DIR}/command.cpp
  ${FW_LIB_DIR}/controller.cpp
  ${FW_LIB_DIR}/detector.cpp
  ${FW_LIB_DIR}/frame_parser.cpp
  ${FW_LIB_DIR}/line_io.cpp
  ${FW_LIB_DIR}/period_estimator.cpp
  ${FW_LIB_DIR}/shutter.cpp)
# ELF, fw_sim, fw_pty_host and the fuzzer are built here, not in the source tree; the other
# packages' tests find them here.
set(FW_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR}/bin)
set(TRIGGER_FIRMWARE_BUILD_DIR ${FW_BUILD_DIR} CACHE INTERNAL
  "trigger_firmware: camera_trigger.elf, fw_sim (target firmware_sim_build) and fw_pty_host")

# The sources, so an install space can still build and flash the board (`make -C
# share/trigger_firmware BUILD_DIR=... elf upload`) and the demo's simavr backend can build the ELF.
install(FILES Makefile README.md DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY camera_trigger lib sim DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# scripts/fuzz.sh (long fuzzing runs) and scripts/measure_latency.py (latency figures) are
# developer tools of the source tree (they find the library and the build beside themselves).
#catkin_lint: ignore uninstalled_script

if(CATKIN_ENABLE_TESTING)
  # --- host unit tests of the library ---
  catkin_add_gtest(firmware_trigger_test
    ${FIRMWARE_DIR}/test/host/test_frame_parser.cpp
    ${FIRMWARE_DIR}/test/host/test_detector.cpp
    ${FIRMWARE_DIR}/test/host/test_predictive.cpp
    ${FIRMWARE_DIR}/test/host/test_commands.cpp
    ${FIRMWARE_DIR}/test/host/test_watchdog.cpp
    ${FIRMWARE_DIR}/test/host/test_seed.cpp
    ${FIRMWARE_DIR}/test/host/test_main.cpp
    ${FW_LIB_SOURCES})
  if(TARGET firmware_trigger_test)
    target_include_directories(firmware_trigger_test PRIVATE ${FW_LIB_DIR} ${FIRMWARE_DIR}/test/host)
    target_compile_options(firmware_trigger_test PRIVATE -Wall -Wextra)
  endif()

  # --- bounded libFuzzer run (clang: the catkin toolchain is gcc, so the fuzzer is a custom command) ---
  find_program(FW_CLANGXX NAMES clang++-14 clang++)
  if(NOT FW_CLANGXX)
    message(WARNING "firmware: clang++ not found (install clang libclang-rt-14-dev); the fuzz test will fail")
    set(FW_CLANGXX clang++)
  endif()
  set(FW_FUZZ_SECONDS 20 CACHE STRING "firmware: seconds of the libFuzzer run in run_tests")
  set(FW_FUZZER ${FW_BUILD_DIR}/fw_parser_fuzz)
  add_custom_command(OUTPUT ${FW_FUZZER}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${FW_BUILD_DIR}
    COMMAND ${FW_CLANGXX} -std=c++17 -g -O1 -Wall -Wextra -fsanitize=fuzzer,address,undefined
      -fno-sanitize-recover=undefined -I${FW_LIB_DIR} ${FIRMWARE_DIR}/test/fuzz/fuzz_parser.cpp
      ${FW_LIB_SOURCES} -o ${FW_FUZZER}
    DEPENDS ${FIRMWARE_DIR}/test/fuzz/fuzz_parser.cpp ${FW_LIB_SOURCES}
    COMMENT "firmware: building the libFuzzer target"
    VERBATIM)
  add_custom_target(firmware_fuzzer DEPENDS ${FW_FUZZER})
  catkin_run_tests_target("fuzz" "firmware_fuzz" "fuzz-firmware_fuzz.xml"
    COMMAND "/usr/bin/python3 ${FIRMWARE_DIR}/test/fuzz/run_fuzz.py --fuzzer ${FW_FUZZER} --seconds ${FW_FUZZ_SECONDS} --artifacts ${FW_BUILD_DIR}/fuzz_artifacts --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/fuzz-firmware_fuzz.xml"
    DEPENDENCIES firmware_fuzzer)

  # --- the real ELF in simavr ---
  find_program(FW_MAKE NAMES make gmake)
  add_custom_target(firmware_sim_build
    COMMAND ${FW_MAKE} --no-print-directory -C ${FIRMWARE_DIR} BUILD_DIR=${FW_BUILD_DIR} elf sim
    COMMENT "firmware: building camera_trigger.elf (arduino-mk) and fw_sim"
    VERBATIM)
  catkin_run_tests_target("pytest" "firmware_sim" "pytest-firmware_sim.xml"
    COMMAND "${CMAKE_COMMAND} -E env FW_BUILD_DIR=${FW_BUILD_DIR} /usr/bin/python3 -m pytest -q -p no:cacheprovider ${FIRMWARE_DIR}/test/sim --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-firmware_sim.xml"
    WORKING_DIRECTORY ${FIRMWARE_DIR}/test/sim
    DEPENDENCIES firmware_sim_build)
  if(TARGET turbine_sim_make_rangefinder_stream)  # rosrun turbine_sim make_rangefinder_stream
    add_dependencies(run_tests_${PROJECT_NAME}_pytest_firmware_sim turbine_sim_make_rangefinder_stream)
  endif()

  # --- the library in real time on a pty (camera_trigger's bridge_seed rostest) ---
  # A test fixture, never installed (the target name says "test", which catkin_lint accepts).
  add_executable(firmware_test_pty_host ${FIRMWARE_DIR}/test/pty/fw_pty_host.cpp ${FW_LIB_SOURCES})
  target_include_directories(firmware_test_pty_host PRIVATE ${FW_LIB_DIR})
  target_compile_options(firmware_test_pty_host PRIVATE -Wall -Wextra)
  set_target_properties(firmware_test_pty_host PROPERTIES OUTPUT_NAME fw_pty_host
    RUNTIME_OUTPUT_DIRECTORY ${FW_BUILD_DIR})
endif()
