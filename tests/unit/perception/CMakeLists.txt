find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
if(NOT TARGET apriltag::apriltag)
  find_package(apriltag REQUIRED)
endif()
samfov_add_test(test_perception_camera
  SOURCES test_camera_model.cpp test_camera_io.cpp
  DEPS samfov::perception ${OpenCV_LIBS})
samfov_add_test(test_perception_apriltag
  SOURCES test_apriltag_real_data.cpp test_apriltag_synthetic.cpp test_bad_input.cpp
  DEPS samfov::perception ${OpenCV_LIBS} apriltag::apriltag)
samfov_add_test(test_perception_box
  SOURCES test_box_pose.cpp
  DEPS samfov::perception ${OpenCV_LIBS} apriltag::apriltag
  TIMEOUT 300)
samfov_add_test(test_perception_tracking
  SOURCES test_target_tracker.cpp test_tracked_detector.cpp
  DEPS samfov::perception ${OpenCV_LIBS} apriltag::apriltag
  TIMEOUT 300)
