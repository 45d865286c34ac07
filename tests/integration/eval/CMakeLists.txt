# samfov eval on the shipped recording: accuracy against its ground truth, occlusion flags
# against the renderer's labels, bad inputs, and shards merged against one unsharded run.
find_package(nlohmann_json REQUIRED)
samfov_add_test(test_eval
  SOURCES test_eval.cpp
  DEPS samfov::eval samfov::render samfov::dataset samfov::model samfov::perception
       nlohmann_json::nlohmann_json
  LABELS integration TIMEOUT 600)
add_dependencies(test_eval samfov)
