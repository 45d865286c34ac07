# The ViSP hand-eye and eye-to-hand examples of calib/README.md, run as documented (samfov CLI).
samfov_add_test(calibration_visp_cli_test SOURCES test_visp_cli.cpp
  DEPS samfov::calibration LABELS integration TIMEOUT 300)
add_dependencies(calibration_visp_cli_test samfov)
# The shipped samfov_poses.csv and samfov_camera.yaml are what tools/convert_visp_hand_eye.py writes.
add_test(NAME calibration_visp_converted_files_current
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/convert_visp_hand_eye.py --check)
set_tests_properties(calibration_visp_converted_files_current PROPERTIES LABELS integration TIMEOUT 60)
