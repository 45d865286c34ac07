find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)
if(NOT TARGET apriltag::apriltag)
  find_package(apriltag REQUIRED)
  set_target_properties(apriltag::apriltag PROPERTIES IMPORTED_GLOBAL TRUE)
endif()
# OpenCV (findChessboardCorners, cornerSubPix, projectPoints) and libapriltag are the
# independent peers the renders are checked against.
samfov_add_test(test_render
  SOURCES test_planar_target.cpp test_scene_render.cpp render_test_util.cpp
  DEPS samfov::render samfov::perception ${OpenCV_LIBS} apriltag::apriltag
  TIMEOUT 300)
# The closed-loop mode (loopRenderOptions): corner accuracy against the 3x default with
# samfov's AprilTag detector, reuse of results, seeds, the CPU lens remap, the fast noise.
samfov_add_test(test_render_loop
  SOURCES test_loop_mode.cpp render_test_util.cpp
  DEPS samfov::render samfov::perception ${OpenCV_LIBS}
  TIMEOUT 120)
