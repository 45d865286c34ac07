find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
if(NOT TARGET apriltag::apriltag)
  # apriltag's config fails when loaded a second time; load it once and make it global so that
  # tests and calibration link it too.
  find_package(apriltag REQUIRED)
  set_target_properties(apriltag::apriltag PROPERTIES IMPORTED_GLOBAL TRUE)
endif()
find_package(Ceres REQUIRED)
samfov_add_module(perception
  SOURCES camera_model.cpp camera_io.cpp apriltag_detector.cpp tag_corner_refinement.cpp apriltag_family.cpp tag_pose.cpp image_io.cpp box_pose.cpp hole_detector.cpp tracked_detector.cpp target_tracker.cpp
  DEPS samfov::model
  PRIVATE_DEPS ${OpenCV_LIBS} apriltag::apriltag Ceres::ceres)
