find_package(yaml-cpp REQUIRED)
samfov_add_module(core
  SOURCES error.cpp rotation.cpp yaml_util.cpp csv.cpp
  DEPS Eigen3::Eigen yaml-cpp)
