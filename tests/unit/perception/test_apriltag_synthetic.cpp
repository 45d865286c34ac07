// AprilTag detector on exactly rasterised tags (synthetic_tag.hpp): pixel convention, corner
// order, corner accuracy, pose, ROI detection identical to full-frame detection.
#include <gtest/gtest.h>

#include "samfov/core/rotation.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/tag_corner_refinement.hpp"
#include "samfov/perception/tag_pose.hpp"
#include "synthetic_tag.hpp"

namespace samfov {
namespace {

struct Case {
  Eigen::Isometry3d T_C_tag;
  int id;
};

std::vector<Case> cases() {
  return {
      {test::poseLookingAt(0.9, 0.25, -0.15, 0.3, {-0.12, -0.05}), 3},
      {test::poseLookingAt(1.1, -0.4, 0.2, 2.0, {0.15, 0.08}), 17},
      {test::poseLookingAt(0.7, 0.1, 0.5, -1.2, {0.02, 0.1}), 42},
      {test::poseLookingAt(1.3, 0.6, 0.0, 3.0, {0.25, -0.15}), 0},
  };
}

// Four tags apart from each other in one image.
std::vector<Case> layout() {
  return {
      {test::poseLookingAt(1.0, 0.25, -0.15, 0.3, {-0.25, -0.18}), 3},
      {test::poseLookingAt(1.0, -0.4, 0.2, 2.0, {0.25, -0.18}), 17},
      {test::poseLookingAt(1.0, 0.1, 0.5, -1.2, {-0.25, 0.18}), 42},
      {test::poseLookingAt(1.0, 0.6, 0.0, 3.0, {0.25, 0.18}), 0},
  };
}

CameraModel camera() { return makePinholeCamera(1280, 960, 70.0 * M_PI / 180.0); }

TEST(AprilTagSynthetic, CornersInOpenCvConventionAndDetPOrder) {
  const CameraModel cam = camera();
  const double size = 0.08;
  for (const bool refine_corners : {false, true})
    for (double decimate : {1.0, 2.0}) {
      AprilTagParams params;
      params.decimate = decimate;
      params.refine_corners = refine_corners;
      AprilTagDetector detector(params);
      Eigen::Vector2d mean_raw_offset = Eigen::Vector2d::Zero();
      int count = 0;
      double max_error = 0.0;
      for (const Case& c : cases()) {
        GrayImage image = test::uniformImage(cam.width, cam.height, 128);
        test::rasteriseTag(cam, c.T_C_tag, test::tag36h11Texture(c.id), size, &image);
        const auto detections = detector.detect(image.view());
        ASSERT_EQ(detections.size(), 1u) << "id " << c.id << " decimate " << decimate;
        EXPECT_EQ(detections[0].id, c.id);
        EXPECT_EQ(detections[0].hamming, 0);
        const auto truth = test::trueCorners(cam, c.T_C_tag, size);
        for (int k = 0; k < 4; ++k) {
          const double error = (detections[0].corners[k] - truth[k]).norm();
          max_error = std::max(max_error, error);
          EXPECT_LT(error, refine_corners ? 0.05 : 0.15)
              << "id " << c.id << " corner " << k << " decimate " << decimate;
          // libapriltag's raw output is ours + kLibApriltagPixelOffset.
          mean_raw_offset += detections[0].corners[k] +
                             Eigen::Vector2d::Constant(kLibApriltagPixelOffset) - truth[k];
          ++count;
        }
      }
      mean_raw_offset /= count;
      // The convention check: libapriltag's own corners sit +0.5 px from OpenCV's in x and y.
      EXPECT_NEAR(mean_raw_offset.x(), 0.5, refine_corners ? 0.02 : 0.06);
      EXPECT_NEAR(mean_raw_offset.y(), 0.5, refine_corners ? 0.02 : 0.06);
      std::printf(
          "[synthetic] refine_corners %s decimate %.0f: max corner error %.4f px, mean (corner + "
          "0.5 - truth) (%.4f, %.4f) px\n",
          refine_corners ? "on " : "off", decimate, max_error, mean_raw_offset.x(),
          mean_raw_offset.y());
    }
}

TEST(AprilTagSynthetic, HomographyMapsTagCornersToTheCorners) {
  // libapriltag's H maps (-1, 1), (1, 1), (1, -1), (-1, -1) to det->p[0..3] and (0, 0) to the
  // centre; the refined detection's H (rebuilt from its corners) keeps that correspondence.
  const CameraModel cam = camera();
  const std::array<Eigen::Vector2d, 4> tag = {Eigen::Vector2d(-1, 1), Eigen::Vector2d(1, 1),
                                              Eigen::Vector2d(1, -1), Eigen::Vector2d(-1, -1)};
  for (const bool refine_corners : {false, true}) {
    AprilTagParams params;
    params.refine_corners = refine_corners;
    AprilTagDetector detector(params);
    for (const Case& c : cases()) {
      GrayImage image = test::uniformImage(cam.width, cam.height, 128);
      test::rasteriseTag(cam, c.T_C_tag, test::tag36h11Texture(c.id), 0.08, &image);
      const auto detections = detector.detect(image.view());
      ASSERT_EQ(detections.size(), 1u);
      const TagDetection& d = detections[0];
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d p = (d.H * tag[k].homogeneous()).hnormalized();
        EXPECT_LT((p - d.corners[k]).norm(), 1e-6) << "corner " << k;
      }
      EXPECT_LT(((d.H * Eigen::Vector3d::UnitZ()).hnormalized() - d.center).norm(), 1e-6);
    }
  }
}

TEST(AprilTagSynthetic, CornerRefinementConvergesFromOffsetStartsAndRejectsBlankImages) {
  const CameraModel cam = camera();
  const Case c = cases()[1];
  GrayImage image = test::uniformImage(cam.width, cam.height, 128);
  test::rasteriseTag(cam, c.T_C_tag, test::tag36h11Texture(c.id), 0.08, &image);
  const auto truth = test::trueCorners(cam, c.T_C_tag, 0.08);
  // Starts up to 0.8 px off every corner (more than libapriltag's decimated quads are) converge
  // to the true corners.
  for (const Eigen::Vector2d& shift : {Eigen::Vector2d(0.8, 0.0), Eigen::Vector2d(-0.5, 0.6)}) {
    std::array<Eigen::Vector2d, 4> corners = truth;
    for (int k = 0; k < 4; ++k) corners[k] += (k % 2 == 0 ? 1.0 : -1.0) * shift;
    const CornerRefinementResult r = refineQuadCorners(image.view(), &corners);
    ASSERT_TRUE(r.ok);
    EXPECT_GT(r.edge_points, 100);
    for (int k = 0; k < 4; ++k) EXPECT_LT((corners[k] - truth[k]).norm(), 0.02) << k;
  }
  // No edges: the refinement fails and leaves the corners alone.
  const GrayImage blank = test::uniformImage(cam.width, cam.height, 128);
  std::array<Eigen::Vector2d, 4> corners = truth;
  EXPECT_FALSE(refineQuadCorners(blank.view(), &corners).ok);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(corners[k], truth[k]);
  // A quad partly outside the image is refined from the edge samples that are inside, or fails;
  // it never moves a corner by more than max_corner_shift_px.
  std::array<Eigen::Vector2d, 4> outside = truth;
  for (auto& p : outside) p += Eigen::Vector2d(-truth[0].x() - 10.0, 0.0);
  const std::array<Eigen::Vector2d, 4> before = outside;
  refineQuadCorners(image.view(), &outside);
  for (int k = 0; k < 4; ++k) EXPECT_LE((outside[k] - before[k]).norm(), 2.0 + 1e-9);
}

TEST(AprilTagSynthetic, IppePoseRecoversTruePose) {
  const CameraModel cam = camera();
  const double size = 0.08;
  AprilTagParams params;
  params.decimate = 1.0;
  AprilTagDetector detector(params);
  for (const Case& c : cases()) {
    GrayImage image = test::uniformImage(cam.width, cam.height, 128);
    test::rasteriseTag(cam, c.T_C_tag, test::tag36h11Texture(c.id), size, &image);
    const auto detections = detector.detect(image.view());
    ASSERT_EQ(detections.size(), 1u);
    const TagPose ippe = estimateTagPoseIppe(cam, detections[0].corners, size);
    ASSERT_TRUE(ippe.valid);
    const double t_err = (ippe.T_C_tag.translation() - c.T_C_tag.translation()).norm();
    const double r_err = rotationAngle(ippe.T_C_tag.linear().transpose() * c.T_C_tag.linear());
    EXPECT_LT(t_err, 0.004 * c.T_C_tag.translation().norm());
    EXPECT_LT(r_err, 1.0 * M_PI / 180.0);
    EXPECT_LT(ippe.reprojection_rms_px, 0.15);
    const TagPose lib = estimateTagPoseApriltag(cam, detections[0], size);
    ASSERT_TRUE(lib.valid);
    EXPECT_LT((lib.T_C_tag.translation() - c.T_C_tag.translation()).norm(),
              0.01 * c.T_C_tag.translation().norm());
    std::printf(
        "[synthetic] id %d at %.2f m: IPPE %.2f mm %.3f deg (rms %.3f px, alt %.3f px); "
        "estimate_tag_pose %.2f mm %.3f deg\n",
        c.id, c.T_C_tag.translation().norm(), 1e3 * t_err, r_err * 180 / M_PI,
        ippe.reprojection_rms_px, ippe.alternative_rms_px,
        1e3 * (lib.T_C_tag.translation() - c.T_C_tag.translation()).norm(),
        rotationAngle(lib.T_C_tag.linear().transpose() * c.T_C_tag.linear()) * 180 / M_PI);
  }
}

TEST(AprilTagSynthetic, AlignedRegionGivesTheFullFrameDetections) {
  const CameraModel cam = camera();
  GrayImage image = test::uniformImage(cam.width, cam.height, 128);
  const auto all = layout();
  for (const Case& c : all)
    test::rasteriseTag(cam, c.T_C_tag, test::tag36h11Texture(c.id), 0.08, &image);
  for (double decimate : {1.0, 2.0}) {
    AprilTagParams params;
    params.decimate = decimate;
    AprilTagDetector detector(params);
    const auto full = detector.detect(image.view());
    ASSERT_EQ(full.size(), all.size());
    for (const TagDetection& d : full) {
      double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
      for (const auto& p : d.corners) {
        umin = std::min(umin, p.x());
        umax = std::max(umax, p.x());
        vmin = std::min(vmin, p.y());
        vmax = std::max(vmax, p.y());
      }
      const int margin = 40;
      const auto roi = detector.detectInRegion(
          image.view(), static_cast<int>(umin) - margin, static_cast<int>(vmin) - margin,
          static_cast<int>(umax - umin) + 2 * margin, static_cast<int>(vmax - vmin) + 2 * margin);
      ASSERT_EQ(roi.size(), 1u);
      EXPECT_EQ(roi[0].id, d.id);
      for (int k = 0; k < 4; ++k) EXPECT_LT((roi[0].corners[k] - d.corners[k]).norm(), 0.05);
    }
  }
}

TEST(AprilTagSynthetic, ThreadCountDoesNotChangeResults) {
  const CameraModel cam = camera();
  GrayImage image = test::uniformImage(cam.width, cam.height, 128);
  for (const Case& c : layout())
    test::rasteriseTag(cam, c.T_C_tag, test::tag36h11Texture(c.id), 0.08, &image);
  AprilTagParams one;
  AprilTagParams two = one;
  two.threads = 2;
  const auto a = AprilTagDetector(one).detect(image.view());
  const auto b = AprilTagDetector(two).detect(image.view());
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    for (int k = 0; k < 4; ++k) EXPECT_LT((a[i].corners[k] - b[i].corners[k]).norm(), 1e-9);
  }
}

}  // namespace
}  // namespace samfov
