find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
samfov_add_test(calibration_intrinsics_real_test SOURCES test_intrinsics_real.cpp
  DEPS samfov::calibration ${OpenCV_LIBS})
samfov_add_test(calibration_hand_eye_real_test SOURCES test_hand_eye_real.cpp
  DEPS samfov::calibration)
