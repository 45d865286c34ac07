#pragma once
// Helpers of the renderer tests.

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "samfov/perception/camera_model.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov::test {

/// A camera with an off-centre principal point and fx != fy (so that axis or half-pixel mix-ups
/// show), optionally with realistic radtan distortion.
CameraModel testCamera(bool distorted);

/// cv::projectPoints of p_C (OpenCV is the independent reference of the projection).
cv::Point2d projectWithOpenCv(const CameraModel& cam, const Eigen::Vector3d& p_C, bool distorted);

/// The rendered grey image as a cv::Mat (a copy).
cv::Mat grayMat(const RenderResult& result);

/// Calls `fn` and turns a samfov::Error (e.g. EGL cannot initialise) into a test failure with
/// its message: the renderer must work on CI's machine, so this never skips.
#define SAMFOV_REQUIRE_RENDER(statement)                                            \
  do {                                                                              \
    try {                                                                           \
      statement;                                                                    \
    } catch (const std::exception& e) {                                             \
      FAIL() << "rendering failed (EGL/GLES unavailable or broken?): " << e.what(); \
    }                                                                               \
  } while (0)

}  // namespace samfov::test
