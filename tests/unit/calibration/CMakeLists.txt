find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
samfov_add_test(calibration_intrinsics_real_test SOURCES test_intrinsics_real.cpp
  DEPS samfov::calibration ${OpenCV_LIBS})
samfov_add_test(calibration_hand_eye_real_test SOURCES test_hand_eye_real.cpp
  DEPS samfov::calibration)
if(TARGET samfov_render)
  samfov_add_test(calibration_synthetic_test SOURCES test_synthetic.cpp
    DEPS samfov::calibration samfov::render LABELS integration TIMEOUT 300)
endif()
samfov_add_test(calibration_bad_input_test SOURCES test_bad_input.cpp DEPS samfov::calibration)
add_dependencies(calibration_bad_input_test samfov)  # runs the CLI for the partial report
samfov_add_test(calibration_output_test SOURCES test_output_and_poses.cpp DEPS samfov::calibration)
samfov_add_test(calibration_report_plots_test SOURCES test_report_plots.cpp
  DEPS samfov::calibration ${OpenCV_LIBS})
samfov_add_test(calibration_target_bounds_test SOURCES test_target_bounds.cpp
  DEPS samfov::calibration)
