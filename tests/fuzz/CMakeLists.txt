# One fuzz target per reader (README.md). Each <name>_fuzz.cpp defines LLVMFuzzerTestOneInput.
# With SAMFOV_FUZZ (clang, tools/fuzz.sh): libFuzzer programs bin/fuzz_<name>.
# Otherwise: fuzz_replay_<name>, the same source with replay_main.cpp, and a ctest that feeds it
# every file of corpus/<name>/ and regressions/<name>/ (findings/ holds open crashes, not replayed).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)

if(SAMFOV_FUZZ)
  add_custom_target(samfov_fuzzers)
endif()

function(samfov_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(sources ${name}_fuzz.cpp ${ARG_SOURCES})
  if(SAMFOV_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} ${sources})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    add_dependencies(samfov_fuzzers ${exe})
  else()
    set(exe fuzz_replay_${name})
    add_executable(${exe} ${sources} replay_main.cpp)
    set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
    add_test(NAME fuzz_replay.${name}
      COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
              ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    # Caps OpenCV's decoders as tools/fuzz.sh does (an image target's claimed size).
    set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS "unit;fuzz-replay" TIMEOUT 120
      ENVIRONMENT "OPENCV_IO_MAX_IMAGE_PIXELS=4194304")
  endif()
  target_link_libraries(${exe} PRIVATE ${ARG_DEPS})
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/samfov)
  target_compile_definitions(${exe} PRIVATE SAMFOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  samfov_warnings(${exe})
endfunction()

set(cli ${PROJECT_SOURCE_DIR}/tools/samfov)

samfov_add_fuzz_target(urdf DEPS samfov::model)
samfov_add_fuzz_target(scene DEPS samfov::model)
samfov_add_fuzz_target(scenario DEPS samfov::mission)
samfov_add_fuzz_target(mission DEPS samfov::mission)
samfov_add_fuzz_target(gains DEPS samfov::control)
samfov_add_fuzz_target(fov_config DEPS samfov::fov)
samfov_add_fuzz_target(calibration_target DEPS samfov::calibration)
samfov_add_fuzz_target(camera_yaml DEPS samfov::perception)
samfov_add_fuzz_target(kalibr_camchain DEPS samfov::perception)
samfov_add_fuzz_target(dataset DEPS samfov::dataset)
samfov_add_fuzz_target(poses_csv DEPS samfov::calibration)
samfov_add_fuzz_target(joint_vector SOURCES ${cli}/cli_util.cpp DEPS samfov::model)
# cmd_fov.cpp is #included by targets_json_fuzz.cpp (its parser is file-local), so the target
# links what the fov command links.
samfov_add_fuzz_target(targets_json SOURCES ${cli}/cli_util.cpp
  DEPS samfov::fov samfov::render samfov::perception samfov::model CLI11::CLI11
       nlohmann_json::nlohmann_json ${OpenCV_LIBS})
samfov_add_fuzz_target(image DEPS samfov::perception ${OpenCV_LIBS})
samfov_add_fuzz_target(input_json DEPS samfov::operator_web)
samfov_add_fuzz_target(input_script DEPS samfov::operator_input)
