# FoV optimizer against its judges: brute force (optimality, speed), samfov's own detector on
# rendered views, and the simulator running the hierarchical controller.
samfov_add_test(test_fov_bruteforce SOURCES test_bruteforce.cpp DEPS samfov::fov
  LABELS integration TIMEOUT 600)
target_include_directories(test_fov_bruteforce PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/fov)
if(TARGET samfov_render)
  samfov_add_test(test_fov_render_judge SOURCES test_render_judge.cpp
    DEPS samfov::fov samfov::render samfov::perception
    LABELS integration TIMEOUT 600)
  target_include_directories(test_fov_render_judge PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/fov)
  if(TARGET samfov_mission)
    samfov_add_test(test_fov_sim_prediction SOURCES test_sim_prediction.cpp
      DEPS samfov::fov samfov::render samfov::mission samfov::sim
      LABELS integration TIMEOUT 900)
    target_include_directories(test_fov_sim_prediction PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/fov)
  endif()
endif()
