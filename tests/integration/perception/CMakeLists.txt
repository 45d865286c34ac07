# No false holes: detection and tracking on rendered sequences of the default scene, cam0 and
# cam1, with the hole hidden by the arm and visible (needs EGL; src/samfov/render).
if(TARGET samfov_render)
  samfov_add_test(test_perception_no_false_holes SOURCES test_no_false_holes.cpp
    DEPS samfov::perception samfov::render
    LABELS integration TIMEOUT 300)
endif()
