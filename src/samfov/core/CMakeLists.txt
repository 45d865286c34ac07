find_package(yaml-cpp REQUIRED)
samfov_add_module(core
  SOURCES error.cpp input_file.cpp rotation.cpp yaml_util.cpp csv.cpp resources.cpp
  DEPS Eigen3::Eigen yaml-cpp)
# resources.cpp: where the shipped files are, from a build tree and from an install.
set_source_files_properties(resources.cpp PROPERTIES COMPILE_DEFINITIONS
  "SAMFOV_SOURCE_DATA_DIR=\"${PROJECT_SOURCE_DIR}\";SAMFOV_BINARY_DIR=\"${PROJECT_BINARY_DIR}\";SAMFOV_INSTALL_DATA_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/samfov\"")
