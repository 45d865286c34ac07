// ROI-tracked detection on a moving sequence gives the full-frame detections: same ids, corners
// within 0.05 px; it falls back to the full frame when a tag goes missing.
#include <gtest/gtest.h>

#include <chrono>

#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/tracked_detector.hpp"
#include "synthetic_scene.hpp"

namespace samfov {
namespace {

TEST(TrackedDetector, SequenceMatchesFullFrameDetection) {
  const CameraModel cam =
      loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
  const Scene scene = loadScene(defaultScenePath());
  // The corner refinement samples the full image around each quad, so it gives the full frame's
  // answer on a crop too.
  for (const bool refine_corners : {false, true})
    for (double decimate : {1.0, 2.0}) {
      AprilTagParams params;
      params.decimate = decimate;
      params.refine_corners = refine_corners;
      AprilTagDetector full(params);
      TrackedTagDetector tracked(params);
      int full_frames = 0, frames = 0;
      double worst = 0.0, full_s = 0.0, tracked_s = 0.0;
      for (int i = 0; i < 8; ++i) {
        // The camera sweeps around the box, the tags move ~8 px per frame.
        const Eigen::Isometry3d T_C_O =
            test::cameraLookingAtBox(1.2, 55 * M_PI / 180, (200 + 1.0 * i) * M_PI / 180,
                                     Eigen::Vector3d(0.002 * i, 0.0, 0.0));
        const GrayImage image = test::renderBoxTop(cam, scene, T_C_O, {}, 2.0, 3);
        const auto t0 = std::chrono::steady_clock::now();
        const auto expected = full.detect(image.view());
        const auto t1 = std::chrono::steady_clock::now();
        const auto got = tracked.detect(image.view());
        const auto t2 = std::chrono::steady_clock::now();
        if (i > 0) {
          full_s += std::chrono::duration<double>(t1 - t0).count();
          tracked_s += std::chrono::duration<double>(t2 - t1).count();
        }
        full_frames += tracked.lastStats().full_frame;
        ++frames;
        ASSERT_EQ(expected.size(), 4u);
        ASSERT_EQ(got.size(), expected.size()) << "frame " << i;
        for (std::size_t k = 0; k < got.size(); ++k) {
          EXPECT_EQ(got[k].id, expected[k].id);
          for (int c = 0; c < 4; ++c) {
            const double d = (got[k].corners[c] - expected[k].corners[c]).norm();
            worst = std::max(worst, d);
            EXPECT_LT(d, 0.05) << "frame " << i << " id " << got[k].id;
          }
        }
      }
      EXPECT_EQ(full_frames, 1);  // only the first frame
      std::printf(
          "[tracked] refine_corners %s decimate %.0f: %d frames, %d full-frame, worst corner "
          "difference %.2e px, "
          "full %.1f ms/frame, tracked %.1f ms/frame (x%.1f)\n",
          refine_corners ? "on " : "off", decimate, frames, full_frames, worst,
          1e3 * full_s / (frames - 1), 1e3 * tracked_s / (frames - 1), full_s / tracked_s);
    }
}

TEST(TrackedDetector, FallsBackToFullFrameWhenATagIsMissing) {
  const CameraModel cam =
      loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
  const Scene scene = loadScene(defaultScenePath());
  TrackedTagDetector tracked(AprilTagParams{});
  const Eigen::Isometry3d T_a = test::cameraLookingAtBox(1.2, 55 * M_PI / 180, 200 * M_PI / 180);
  const GrayImage a = test::renderBoxTop(cam, scene, T_a, {}, 0.0, 3);
  ASSERT_EQ(tracked.detect(a.view()).size(), 4u);
  EXPECT_TRUE(tracked.lastStats().full_frame);
  ASSERT_EQ(tracked.detect(a.view()).size(), 4u);
  EXPECT_FALSE(tracked.lastStats().full_frame);
  // The box jumps far away in the image: the ROIs miss it, the full frame finds it.
  const Eigen::Isometry3d T_b = test::cameraLookingAtBox(1.2, 55 * M_PI / 180, 200 * M_PI / 180,
                                                         Eigen::Vector3d(0.0, 0.35, 0.0));
  const GrayImage b = test::renderBoxTop(cam, scene, T_b, {}, 0.0, 3);
  EXPECT_EQ(tracked.detect(b.view()).size(), 4u);
  EXPECT_TRUE(tracked.lastStats().fallback);
  EXPECT_TRUE(tracked.lastStats().full_frame);
}

}  // namespace
}  // namespace samfov
