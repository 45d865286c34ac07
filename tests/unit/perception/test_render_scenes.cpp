// Perception on images of src/samfov/render (EGL/GLES3), whose true poses are known: multi-tag
// box pose and hole at 1.2 m with cam0 1280x960, occlusion by the arm reported instead of a wrong
// pose (the tag corners themselves: test_render_tag_corners.cpp).
#include <gtest/gtest.h>

#include "rendered_views.hpp"

#include "samfov/core/rotation.hpp"
#include "samfov/model/inverse_kinematics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/hole_detector.hpp"
#include "samfov/perception/tag_pose.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov {
namespace {

using test::cam0;
using test::cameraAround;
using test::viewOf;

TEST(RenderedScenes, BoxPoseAndHoleAt1200mmFromCam0) {
  const RobotModel model = loadUrdf(defaultUrdfPath());
  const Scene scene = loadScene(defaultScenePath());
  const SceneRenderer renderer(model, scene);
  const CameraModel cam = cam0();
  RenderOptions options;
  options.draw_robot = false;
  options.noise_std = 2.0;
  options.supersample = 3;
  AprilTagDetector detector(AprilTagParams{});
  for (const auto& [elevation, azimuth] :
       std::vector<std::pair<double, double>>{{55, 200}, {40, 150}, {70, 250}}) {
    const Eigen::Isometry3d T_W_C = cameraAround(scene, 1.2, elevation, azimuth);
    const RenderResult image = renderer.render(cam, T_W_C, VectorN::Zero(), options);
    const auto detections = detector.detect(viewOf(image));
    ASSERT_EQ(detections.size(), 4u);
    const BoxPose box = estimateBoxPose(cam, scene, detections);
    ASSERT_TRUE(box.ok());
    const double t_err = (box.T_C_O.translation() - image.T_C_O.translation()).norm();
    const double r_err = rotationAngle(box.T_C_O.linear().transpose() * image.T_C_O.linear());
    EXPECT_LT(t_err, 0.002);
    EXPECT_LT(r_err, 0.2 * M_PI / 180);
    double single_t_sum = 0.0, single_r_min = 1e9;
    CameraModel pinhole = cam;
    pinhole.distortion = {0, 0, 0, 0, 0};
    for (const TagDetection& d : detections) {
      TagDetection u = d;
      for (auto& p : u.corners) p = undistortPixel(cam, p);
      u.center = undistortPixel(cam, d.center);
      const TagMarker* tag = scene.findTag(d.id);
      const TagPose single = estimateTagPoseApriltag(pinhole, u, tag->size_m);
      const Eigen::Isometry3d T = single.T_C_tag * tag->T_O_tag.inverse();
      single_t_sum += (T.translation() - image.T_C_O.translation()).norm();
      single_r_min =
          std::min(single_r_min, rotationAngle(T.linear().transpose() * image.T_C_O.linear()));
    }
    EXPECT_LT(t_err, single_t_sum / detections.size());
    EXPECT_LT(r_err, single_r_min);
    const HoleDetection hole = detectHole(cam, scene, viewOf(image), &box);
    ASSERT_TRUE(hole.found);
    EXPECT_EQ(hole.method, HoleMethod::kPredictedRoi);
    const double hole_err = (hole.center_C - image.T_C_H.translation()).norm();
    EXPECT_LT(hole_err, 0.003);
    std::printf(
        "[render] view (%.0f, %.0f): box %.3f mm %.4f deg (rms %.3f px); single-tag mean %.3f mm, "
        "best %.4f deg; "
        "hole %.3f mm (edge rms %.3f px)\n",
        elevation, azimuth, 1e3 * t_err, r_err * 180 / M_PI, box.rms_px,
        1e3 * single_t_sum / detections.size(), single_r_min * 180 / M_PI, 1e3 * hole_err,
        hole.edge_rms_px);
  }
}

TEST(RenderedScenes, ArmOcclusionIsReportedNotAWrongPose) {
  const RobotModel model = loadUrdf(defaultUrdfPath());
  const Scene scene = loadScene(defaultScenePath());
  const SceneRenderer renderer(model, scene);
  const CameraModel cam = cam0();
  RobotData data;
  AprilTagDetector detector(AprilTagParams{});
  RenderOptions options;
  options.noise_std = 2.0;
  int occluded_cases = 0, wrong = 0, views = 0;
  // Base yaw sweep from the scenarios' start posture, the arm reconfigured (inverse kinematics)
  // so that the peg stays 7 cm over the hole, as the secondary task would: cam0 circles the
  // workspace while the forearm and peg hide tags and the hole from some yaws.
  VectorN q;
  q << 0, 0, -16.2, 0, 68.3, 0, 84.5, 0;
  q *= M_PI / 180;
  forwardKinematics(model, data, q);
  const Eigen::Isometry3d T_W_E = framePose(model, data, model.ee_frame);
  IkOptions ik;
  ik.locked[0] = true;
  for (double yaw_deg = -60; yaw_deg <= 150; yaw_deg += 15) {
    q[0] = yaw_deg * M_PI / 180;
    const IkResult held = solveFramePoseIk(model, data, model.ee_frame, T_W_E, q, ik);
    ASSERT_EQ(held.status, IkStatus::kConverged) << "yaw " << yaw_deg;
    q = held.q;
    forwardKinematics(model, data, q);
    const Eigen::Isometry3d T_W_C = framePose(model, data, model.cam0_frame);
    const RenderResult image = renderer.render(cam, T_W_C, q, options);
    const auto detections = detector.detect(viewOf(image));
    const BoxPose box = estimateBoxPose(cam, scene, detections);
    ++views;
    // Which tags the labels say are partly hidden (in view, facing, but not all their pixels).
    const auto expected = tagsExpectedInView(cam, scene, image.T_C_O);
    int hidden = 0;
    for (int id : expected) {
      const bool detected = std::any_of(detections.begin(), detections.end(),
                                        [&](const TagDetection& d) { return d.id == id; });
      if (!detected) ++hidden;
    }
    if (hidden > 0 || (expected.size() < scene.tags.size())) ++occluded_cases;
    if (box.ok()) {
      const double t_err = (box.T_C_O.translation() - image.T_C_O.translation()).norm();
      if (t_err > 0.005) ++wrong;
      EXPECT_LT(t_err, 0.005) << "yaw " << yaw_deg;
      // Every expected-but-undetected tag is reported as occluded.
      for (int id : expected) {
        const bool detected = std::any_of(detections.begin(), detections.end(),
                                          [&](const TagDetection& d) { return d.id == id; });
        const auto by_estimate = tagsExpectedInView(cam, scene, box.T_C_O);
        const bool expected_by_estimate =
            std::find(by_estimate.begin(), by_estimate.end(), id) != by_estimate.end();
        if (!detected && expected_by_estimate) {
          EXPECT_NE(std::find(box.occluded_tags.begin(), box.occluded_tags.end(), id),
                    box.occluded_tags.end());
        }
      }
      const HoleDetection hole = detectHole(cam, scene, viewOf(image), &box);
      // With a box pose the hole is found at its place or not at all (never by the direct search).
      EXPECT_EQ(hole.method, HoleMethod::kPredictedRoi) << "yaw " << yaw_deg;
      if (hole.found) {
        EXPECT_LT((hole.center_C - image.T_C_H.translation()).norm(), 0.003) << "yaw " << yaw_deg;
      }
      std::printf(
          "[render occlusion] yaw %4.0f: box ok from %zu tags (%.2f mm), occluded %zu, hole %s "
          "(%s) %s\n",
          yaw_deg, box.used_tags.size(), 1e3 * t_err, box.occluded_tags.size(),
          toString(hole.status), toString(hole.method), hole.reason.c_str());
    } else {
      std::printf("[render occlusion] yaw %4.0f: box %s (%zu detections)\n", yaw_deg,
                  toString(box.status), detections.size());
    }
  }
  EXPECT_EQ(wrong, 0);
  std::printf("[render occlusion] %d views, %d with hidden or out-of-view tags, %d wrong poses\n",
              views, occluded_cases, wrong);
}

}  // namespace
}  // namespace samfov
