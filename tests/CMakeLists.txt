find_package(GTest REQUIRED)
include(GoogleTest)

# samfov_add_test(NAME SOURCES ... DEPS ... [LABELS ...] [TIMEOUT s])
# Unit tests get the label "unit"; slower closed-loop tests pass LABELS integration.
function(samfov_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    SAMFOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SAMFOV_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  samfov_warnings(${name})
  set(labels ${ARG_LABELS})
  if(NOT labels)
    set(labels unit)
  endif()
  set(timeout ${ARG_TIMEOUT})
  if(NOT timeout)
    set(timeout 120)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${timeout}
    DISCOVERY_TIMEOUT 60)
endfunction()

foreach(kind unit integration)
  file(GLOB children LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*)
  foreach(child ${children})
    if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endforeach()
add_subdirectory(fuzz)  # libFuzzer targets; in this build, ctest replays of their corpora
add_subdirectory(install)  # the whole package from an install: every module, examples, data
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/package/CMakeLists.txt)
  add_subdirectory(package)
endif()
