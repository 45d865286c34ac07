find_package(nlohmann_json REQUIRED)
samfov_add_module(eval
  SOURCES sequence_evaluator.cpp sequence_output.cpp campaign_summary.cpp shard.cpp
  DEPS samfov::core samfov::model samfov::perception samfov::dataset samfov::fov
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
