# A minimal downstream project: find the installed samfov and link samfov::model.
cmake_minimum_required(VERSION 3.22)
project(samfov_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(samfov 0.1 REQUIRED)
add_executable(samfov_consumer main.cpp)
target_link_libraries(samfov_consumer PRIVATE samfov::model)
