find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
if(NOT TARGET apriltag::apriltag)
  find_package(apriltag REQUIRED)
endif()
samfov_add_test(test_perception_camera
  SOURCES test_camera_model.cpp test_camera_io.cpp test_camera_file_bad_input.cpp
  DEPS samfov::perception ${OpenCV_LIBS})
samfov_add_test(test_perception_apriltag
  SOURCES test_apriltag_real_data.cpp test_apriltag_synthetic.cpp test_bad_input.cpp
  DEPS samfov::perception ${OpenCV_LIBS} apriltag::apriltag)
# Corners on tag images that samfov's renderer did not draw (independent_tag_images.hpp).
samfov_add_test(test_perception_independent_corners
  SOURCES test_independent_tag_corners.cpp
  DEPS samfov::perception apriltag::apriltag
  TIMEOUT 300)
samfov_add_test(test_perception_box
  SOURCES test_box_pose.cpp test_hole_consistency.cpp
  DEPS samfov::perception ${OpenCV_LIBS} apriltag::apriltag
  TIMEOUT 300)
samfov_add_test(test_perception_tracking
  SOURCES test_target_tracker.cpp test_tracked_detector.cpp
  DEPS samfov::perception ${OpenCV_LIBS} apriltag::apriltag
  TIMEOUT 300)
# Perception on the offscreen renderer's images (needs EGL; src/samfov/render).
if(TARGET samfov_render)
  samfov_add_test(test_perception_render
    SOURCES test_render_scenes.cpp
    DEPS samfov::perception samfov::render
    LABELS integration TIMEOUT 300)
  samfov_add_test(test_perception_render_tag_corners
    SOURCES test_render_tag_corners.cpp
    DEPS samfov::perception samfov::render
    LABELS integration TIMEOUT 300)
endif()
find_package(nlohmann_json REQUIRED)
samfov_add_test(test_perception_cli
  SOURCES test_cli_detect.cpp
          test_cli_detect_urdf.cpp
  DEPS samfov::perception apriltag::apriltag nlohmann_json::nlohmann_json)
add_dependencies(test_perception_cli samfov)
