// Multi-tag box pose, hole detection and occlusion on exactly rasterised box-top scenes
// (synthetic_scene.hpp) seen by the default cam0 (1280x960, with distortion) at 1.2 m.
#include <gtest/gtest.h>

#include "samfov/core/rotation.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/hole_detector.hpp"
#include "samfov/perception/tag_pose.hpp"
#include "synthetic_scene.hpp"

namespace samfov {
namespace {

CameraModel cam0() {
  return loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
}
Scene scene() { return loadScene(defaultScenePath()); }

double translationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}
double rotationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return rotationAngle(a.linear().transpose() * b.linear());
}

/// Image polygon covering the box-frame rectangle [x0,x1] x [y0,y1] on the top face.
test::ImageOccluder occluderOver(const CameraModel& cam, const Eigen::Isometry3d& T_C_O, double x0,
                                 double x1, double y0, double y1) {
  test::ImageOccluder occ;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0),
                                   Eigen::Vector2d(x1, y1), Eigen::Vector2d(x0, y1)}) {
    Eigen::Vector2d uv;
    project(cam, T_C_O * Eigen::Vector3d(p.x(), p.y(), 0.0), &uv);
    occ.polygon.push_back(uv);
  }
  return occ;
}

struct View {
  double elevation_deg, azimuth_deg;
};

TEST(BoxPose, MultiTagPoseAt1200mmBeatsSingleTagEstimates) {
  const CameraModel cam = cam0();
  const Scene sc = scene();
  AprilTagDetector detector(AprilTagParams{});
  for (const View& view : {View{55, 200}, View{40, 150}, View{70, 250}}) {
    const Eigen::Isometry3d T_C_O = test::cameraLookingAtBox(1.2, view.elevation_deg * M_PI / 180,
                                                             view.azimuth_deg * M_PI / 180);
    const GrayImage image = test::renderBoxTop(cam, sc, T_C_O, {}, 2.0);
    const auto detections = detector.detect(image.view());
    ASSERT_EQ(detections.size(), 4u);
    const BoxPose box = estimateBoxPose(cam, sc, detections);
    ASSERT_TRUE(box.ok()) << toString(box.status);
    EXPECT_EQ(box.used_tags.size(), 4u);
    EXPECT_TRUE(box.occluded_tags.empty());
    const double t_err = translationError(box.T_C_O, T_C_O),
                 r_err = rotationError(box.T_C_O, T_C_O);
    EXPECT_LT(t_err, 0.002);
    EXPECT_LT(r_err, 0.2 * M_PI / 180);
    EXPECT_LT(box.rms_px, 0.5);
    // Covariance: symmetric positive definite, translation sigma of the order of the error.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(box.covariance);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
    const double sigma_t = std::sqrt(box.covariance.bottomRightCorner<3, 3>().trace());
    EXPECT_LT(sigma_t, 0.005);

    // Peer: libapriltag's estimate_tag_pose on each tag alone (on undistorted corners).
    CameraModel pinhole = cam;
    pinhole.distortion = {0, 0, 0, 0, 0};
    double single_t_sum = 0.0, single_r_min = 1e9;
    for (const TagDetection& d : detections) {
      TagDetection undistorted = d;
      for (auto& p : undistorted.corners) p = undistortPixel(cam, p);
      undistorted.center = undistortPixel(cam, d.center);
      const TagMarker* tag = sc.findTag(d.id);
      const TagPose single = estimateTagPoseApriltag(pinhole, undistorted, tag->size_m);
      ASSERT_TRUE(single.valid);
      const Eigen::Isometry3d T_single = single.T_C_tag * tag->T_O_tag.inverse();
      single_t_sum += translationError(T_single, T_C_O);
      single_r_min = std::min(single_r_min, rotationError(T_single, T_C_O));
      std::printf("[box] view (%.0f, %.0f) tag %d alone: %.2f mm %.3f deg\n", view.elevation_deg,
                  view.azimuth_deg, d.id, 1e3 * translationError(T_single, T_C_O),
                  rotationError(T_single, T_C_O) * 180 / M_PI);
    }
    std::printf("[box] view (%.0f, %.0f) multi-tag: %.3f mm %.4f deg rms %.3f px sigma_t %.3f mm\n",
                view.elevation_deg, view.azimuth_deg, 1e3 * t_err, r_err * 180 / M_PI, box.rms_px,
                1e3 * sigma_t);
    EXPECT_LT(t_err, single_t_sum / detections.size());
    EXPECT_LT(r_err, single_r_min);
  }
}

TEST(BoxPose, HoleFromPredictedRoiWithin3mm) {
  const CameraModel cam = cam0();
  const Scene sc = scene();
  AprilTagDetector detector(AprilTagParams{});
  for (const View& view : {View{55, 200}, View{40, 150}, View{70, 250}}) {
    const Eigen::Isometry3d T_C_O = test::cameraLookingAtBox(1.2, view.elevation_deg * M_PI / 180,
                                                             view.azimuth_deg * M_PI / 180);
    const GrayImage image = test::renderBoxTop(cam, sc, T_C_O, {}, 2.0);
    const BoxPose box = estimateBoxPose(cam, sc, detector.detect(image.view()));
    ASSERT_TRUE(box.ok());
    const HoleDetection hole = detectHole(cam, sc, image.view(), &box);
    ASSERT_TRUE(hole.found);
    EXPECT_EQ(hole.method, HoleMethod::kPredictedRoi);
    const Eigen::Isometry3d T_C_H = T_C_O * sc.T_O_H();
    const double err = (hole.center_C - T_C_H.translation()).norm();
    const double axis_err =
        std::acos(std::clamp(hole.axis_C.dot(T_C_H.linear().col(2)), -1.0, 1.0));
    EXPECT_LT(err, 0.003);
    EXPECT_LT(axis_err, 0.5 * M_PI / 180);
    EXPECT_LT(hole.edge_rms_px, 0.5);
    EXPECT_LT((hole.ellipse.center - hole.predicted.center).norm(), 1.0);
    std::printf(
        "[hole] view (%.0f, %.0f) predicted_roi: centre error %.3f mm, axis %.3f deg, edge rms "
        "%.3f px\n",
        view.elevation_deg, view.azimuth_deg, 1e3 * err, axis_err * 180 / M_PI, hole.edge_rms_px);
  }
}

TEST(BoxPose, OcclusionIsReportedNotAWrongPose) {
  const CameraModel cam = cam0();
  const Scene sc = scene();
  AprilTagDetector detector(AprilTagParams{});
  const Eigen::Isometry3d T_C_O = test::cameraLookingAtBox(1.2, 55 * M_PI / 180, 200 * M_PI / 180);
  const Eigen::Isometry3d T_C_H = T_C_O * sc.T_O_H();

  // An "arm" over the tags at x > 0 (ids 0 and 1): the pose comes from the other two.
  {
    const GrayImage image = test::renderBoxTop(
        cam, sc, T_C_O, {occluderOver(cam, T_C_O, 0.06, 0.21, -0.16, 0.16)}, 2.0);
    const BoxPose box = estimateBoxPose(cam, sc, detector.detect(image.view()));
    ASSERT_TRUE(box.ok());
    EXPECT_EQ(box.used_tags, (std::vector<int>{2, 3}));
    EXPECT_EQ(box.occluded_tags, (std::vector<int>{0, 1}));
    EXPECT_LT(translationError(box.T_C_O, T_C_O), 0.004);
    std::printf("[occlusion] tags 0,1 hidden: pose from 2,3 %.3f mm %.4f deg\n",
                1e3 * translationError(box.T_C_O, T_C_O),
                rotationError(box.T_C_O, T_C_O) * 180 / M_PI);
  }
  // Half of tag 0 hidden: it is not detected, and reported as occluded.
  {
    const GrayImage image = test::renderBoxTop(
        cam, sc, T_C_O, {occluderOver(cam, T_C_O, 0.125, 0.21, 0.04, 0.13)}, 2.0);
    const BoxPose box = estimateBoxPose(cam, sc, detector.detect(image.view()));
    ASSERT_TRUE(box.ok());
    EXPECT_EQ(box.occluded_tags, (std::vector<int>{0}));
    EXPECT_LT(translationError(box.T_C_O, T_C_O), 0.003);
  }
  // Every tag hidden, hole visible: no box pose, the hole is found directly.
  {
    const std::vector<test::ImageOccluder> arms = {
        occluderOver(cam, T_C_O, 0.06, 0.21, -0.16, 0.16),
        occluderOver(cam, T_C_O, -0.21, -0.06, -0.16, 0.16)};
    const GrayImage image = test::renderBoxTop(cam, sc, T_C_O, arms, 2.0);
    const BoxPose box = estimateBoxPose(cam, sc, detector.detect(image.view()));
    EXPECT_EQ(box.status, BoxPoseStatus::kNoTags);
    const Eigen::Vector3d up_C = T_C_O.linear().col(2);
    const HoleDetection hole = detectHole(cam, sc, image.view(), &box, &up_C);
    ASSERT_TRUE(hole.found);
    EXPECT_EQ(hole.status, HoleStatus::kFound);
    EXPECT_EQ(hole.method, HoleMethod::kDirect);
    const double err = (hole.center_C - T_C_H.translation()).norm();
    const double axis_err =
        std::acos(std::clamp(hole.axis_C.dot(T_C_H.linear().col(2)), -1.0, 1.0));
    EXPECT_LT(err, 0.02);
    EXPECT_LT(axis_err, 5 * M_PI / 180);
    std::printf(
        "[occlusion] all tags hidden: hole found directly, centre error %.2f mm, axis %.2f deg\n",
        1e3 * err, axis_err * 180 / M_PI);
  }
  // Hole hidden, tags visible: pose ok, hole reported occluded (not a wrong ellipse, and no
  // direct find elsewhere: with a box pose only its prediction counts).
  {
    const GrayImage image = test::renderBoxTop(
        cam, sc, T_C_O, {occluderOver(cam, T_C_O, -0.04, 0.04, -0.04, 0.04)}, 2.0);
    const BoxPose box = estimateBoxPose(cam, sc, detector.detect(image.view()));
    ASSERT_TRUE(box.ok());
    const HoleDetection hole = detectHole(cam, sc, image.view(), &box);
    EXPECT_FALSE(hole.found);
    EXPECT_EQ(hole.status, HoleStatus::kOccluded) << hole.reason;
    EXPECT_EQ(hole.method, HoleMethod::kPredictedRoi);
  }
}

TEST(BoxPose, WrongTagIsRejectedAsOutlier) {
  const CameraModel cam = cam0();
  const Scene sc = scene();
  AprilTagDetector detector(AprilTagParams{});
  const Eigen::Isometry3d T_C_O = test::cameraLookingAtBox(1.2, 55 * M_PI / 180, 200 * M_PI / 180);
  const GrayImage image = test::renderBoxTop(cam, sc, T_C_O, {}, 2.0);
  auto detections = detector.detect(image.view());
  ASSERT_EQ(detections.size(), 4u);
  for (auto& p : detections[2].corners) p += Eigen::Vector2d(14.0, -9.0);
  const BoxPose box = estimateBoxPose(cam, sc, detections);
  ASSERT_TRUE(box.ok());
  EXPECT_EQ(box.rejected_tags, (std::vector<int>{detections[2].id}));
  EXPECT_LT(translationError(box.T_C_O, T_C_O), 0.003);
  EXPECT_EQ(estimateBoxPose(cam, sc, {}).status, BoxPoseStatus::kNoTags);
}

}  // namespace
}  // namespace samfov
