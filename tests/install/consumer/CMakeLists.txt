# A downstream project built against an installed samfov (tests/install): every module target,
# and the examples exactly as in samfov's tree.
cmake_minimum_required(VERSION 3.22)
project(samfov_install_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

set(SAMFOV_MODULES core model control perception dataset render calibration fov eval sim mission
  operator_input operator_web teleop)
find_package(samfov 0.1 REQUIRED COMPONENTS ${SAMFOV_MODULES})
message(STATUS "samfov ${samfov_VERSION} from ${samfov_DIR}, data in ${samfov_DATA_DIR}")

add_executable(link_all link_all.cpp)
foreach(module ${SAMFOV_MODULES})
  target_link_libraries(link_all PRIVATE samfov::${module})
endforeach()
target_compile_options(link_all PRIVATE -Wall -Wextra -Wpedantic -Werror)

set(SAMFOV_EXAMPLES_DIR "" CACHE PATH "samfov's examples/ folder")
add_subdirectory(${SAMFOV_EXAMPLES_DIR} examples)
