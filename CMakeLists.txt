cmake_minimum_required(VERSION 3.22)
project(samfov VERSION 0.1.0 LANGUAGES CXX)

# ---- options -------------------------------------------------------------------------------------
option(SAMFOV_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(SAMFOV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SAMFOV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SAMFOV_BUILD_BENCHMARKS "Build the Google Benchmark programs in tests/benchmarks" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(SAMFOV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ThreadSanitizer build (tools/check-sanitize.sh --thread runs the tests that use threads under
# it). TSan cannot be combined with ASan, so this is a separate build folder.
option(SAMFOV_SANITIZE_THREAD "Build with ThreadSanitizer (not together with SAMFOV_SANITIZE)" OFF)
if(SAMFOV_SANITIZE_THREAD)
  if(SAMFOV_SANITIZE)
    message(FATAL_ERROR "SAMFOV_SANITIZE_THREAD and SAMFOV_SANITIZE exclude each other: use two build folders")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# libFuzzer targets of tests/fuzz (tools/fuzz.sh configures its own build dir with this on).
# Every library gets the fuzzer's coverage instrumentation; only the fuzz_* programs link
# libFuzzer's main. The normal build keeps the same sources as ctest replays of the corpora.
option(SAMFOV_FUZZ "Build the libFuzzer targets of tests/fuzz with ASan+UBSan (clang only)" OFF)
if(SAMFOV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SAMFOV_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# samfov_add_module(NAME SOURCES ... [DEPS ...]) defines samfov_<name> with the alias samfov::<name>.
# Headers live beside the sources and are included as "samfov/<name>/<file>.hpp".
function(samfov_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(samfov_${name} STATIC ${ARG_SOURCES})
  add_library(samfov::${name} ALIAS samfov_${name})
  set_target_properties(samfov_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(samfov_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(samfov_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  samfov_warnings(samfov_${name})
endfunction()

function(samfov_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wnon-virtual-dtor)
  if(SAMFOV_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# Layers, bottom up (docs/architecture.md, Modules): a module uses only modules listed before it.
# `render` (the offscreen GL renderer) is split out of `sim` so that perception and calibration
# tests can render without Bullet, and the simulator without EGL.
set(SAMFOV_MODULES core model control perception dataset render calibration fov eval sim mission
  operator_input operator_web teleop)
foreach(module ${SAMFOV_MODULES})
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/samfov/${module}/CMakeLists.txt)
    add_subdirectory(src/samfov/${module})
  endif()
endforeach()

add_subdirectory(tools/samfov)

if(SAMFOV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(SAMFOV_FUZZ)
  add_subdirectory(tests/fuzz)  # without GoogleTest: the fuzz build needs only the targets
endif()
if(SAMFOV_BUILD_BENCHMARKS)
  add_subdirectory(tests/benchmarks)
endif()

# Short programs a newcomer copies (examples/README.md); after enable_testing(), as they add ctests.
option(SAMFOV_BUILD_EXAMPLES "Build the programs in examples/" ON)
if(SAMFOV_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# ---- install and package config (find_package(samfov) -> samfov::<module>) ----------------------
# Every module, its headers, the CLI (tools/samfov) and the data the code looks up through
# samfov::dataDir() (core/resources.hpp) under share/samfov, in the source tree's layout.
set(SAMFOV_INSTALLED_MODULES "")
foreach(module ${SAMFOV_MODULES})
  if(TARGET samfov_${module})
    list(APPEND SAMFOV_INSTALLED_MODULES ${module})
    install(TARGETS samfov_${module} EXPORT samfovTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(DIRECTORY src/samfov/${module} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/samfov
      FILES_MATCHING PATTERN "*.hpp")
  endif()
endforeach()
install(EXPORT samfovTargets NAMESPACE samfov:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/samfov)

# Whole folders, so a file added to models/ or calib/ ships without touching this list.
# Recordings and third-party data stay in the source tree (size, licences).
set(SAMFOV_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/samfov)
install(DIRECTORY models calib DESTINATION ${SAMFOV_DATA_INSTALL_DIR} PATTERN "*~" EXCLUDE)
install(DIRECTORY datasets/scenarios datasets/missions datasets/teleop
  DESTINATION ${SAMFOV_DATA_INSTALL_DIR}/datasets PATTERN "*~" EXCLUDE)
# The plot scripts the CLI runs (dataPath("tools/plot_*.py")); the campaign and conversion
# scripts drive a build tree or the third-party data and are not installed.
file(GLOB SAMFOV_PLOT_SCRIPTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/plot_*.py)
install(FILES ${SAMFOV_PLOT_SCRIPTS} DESTINATION ${SAMFOV_DATA_INSTALL_DIR}/tools)

configure_package_config_file(cmake/samfovConfig.cmake.in
  ${CMAKE_BINARY_DIR}/samfovConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/samfov
  PATH_VARS SAMFOV_DATA_INSTALL_DIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/samfovConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/samfovConfig.cmake ${CMAKE_BINARY_DIR}/samfovConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/samfov)
