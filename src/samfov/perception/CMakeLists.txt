find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(apriltag REQUIRED)
find_package(Ceres REQUIRED)
samfov_add_module(perception
  SOURCES camera_model.cpp camera_io.cpp apriltag_detector.cpp tag_pose.cpp
  DEPS samfov::model
  PRIVATE_DEPS ${OpenCV_LIBS} apriltag::apriltag Ceres::ceres)
