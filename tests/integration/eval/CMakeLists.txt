# samfov eval on the shipped recording: accuracy against its ground truth, occlusion flags
# against the renderer's labels, bad inputs, and shards merged against one unsharded run.
find_package(nlohmann_json REQUIRED)
samfov_add_test(test_eval
  SOURCES test_eval.cpp
  DEPS samfov::eval samfov::render samfov::dataset samfov::model samfov::perception
       nlohmann_json::nlohmann_json
  LABELS integration TIMEOUT 600)
add_dependencies(test_eval samfov)
# ViSP's AprilTag benchmark image as a samfov dataset (tools/convert_visp_apriltag.py): the shipped
# samfov_layout/ equals a fresh conversion, and eval's 5-tag box error stays under 10 mm and 0.5 deg.
add_test(NAME eval_visp_apriltag
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/check_visp_eval.py --samfov $<TARGET_FILE:samfov>)
set_tests_properties(eval_visp_apriltag PROPERTIES LABELS integration TIMEOUT 120)
