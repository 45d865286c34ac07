find_package(nlohmann_json REQUIRED)
# Runs the built CLI (${SAMFOV_BINARY_DIR}/bin/samfov) and checks its output against the library.
samfov_add_test(cli_model_test SOURCES cli_model_test.cpp
  DEPS samfov::model nlohmann_json::nlohmann_json)
add_dependencies(cli_model_test samfov)
