find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
if(NOT TARGET apriltag::apriltag)
  find_package(apriltag REQUIRED)  # its config fails when loaded twice (perception loads it)
endif()
find_package(Ceres REQUIRED)
samfov_add_module(calibration
  SOURCES calibration_target.cpp target_detector.cpp intrinsic_calibration.cpp
    hand_eye_calibration.cpp robot_poses.cpp calibration_report.cpp
  DEPS samfov::perception samfov::model
  PRIVATE_DEPS samfov::dataset ${OpenCV_LIBS} apriltag::apriltag Ceres::ceres)
