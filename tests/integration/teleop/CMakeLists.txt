# Teleop sessions on the simulator with scripted operators (fast mode: deterministic), and one
# real-time run that checks the 1 kHz loop while the operator's view is drawn and encoded.
samfov_add_test(test_teleop_sessions
  SOURCES test_teleop_sessions.cpp
  DEPS samfov::teleop samfov::mission samfov::operator_input
  LABELS integration TIMEOUT 600)
# Real time: one ctest with RUN_SERIAL, so nothing else runs beside it under ctest -j2.
add_executable(test_teleop_realtime test_teleop_realtime.cpp)
target_link_libraries(test_teleop_realtime PRIVATE samfov::teleop samfov::mission
  samfov::operator_input GTest::gtest GTest::gtest_main)
target_include_directories(test_teleop_realtime PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_teleop_realtime PRIVATE SAMFOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(test_teleop_realtime PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
samfov_warnings(test_teleop_realtime)
add_test(NAME teleop_realtime COMMAND test_teleop_realtime)
set_tests_properties(teleop_realtime PROPERTIES LABELS integration TIMEOUT 120 RUN_SERIAL TRUE)
samfov_add_test(test_teleop_cli SOURCES test_teleop_cli.cpp DEPS samfov::core
  LABELS integration TIMEOUT 300)
add_dependencies(test_teleop_cli samfov)
# A game controller unplugged mid-motion, through SDL's virtual pad (the test moves it).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SAMFOV_SDL2 REQUIRED IMPORTED_TARGET sdl2)
samfov_add_test(test_teleop_sdl SOURCES test_teleop_sdl.cpp
  DEPS samfov::teleop samfov::mission samfov::operator_input PkgConfig::SAMFOV_SDL2
  LABELS integration TIMEOUT 300)
