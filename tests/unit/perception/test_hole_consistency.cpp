// No false holes, rule by rule, on exactly rasterised box-top scenes (synthetic_scene.hpp) seen
// by the default cam0 at 1.2 m: with a box pose only the predicted place counts (never the
// whole-image search), at the predicted place within a tolerance from the pose's uncertainty and
// at the predicted size; a hidden predicted mouth (rim not seen, or the caller's occlusion mask)
// is kOccluded; without a box pose the direct search rejects blobs on tags, implausible ranges and
// a foreshortening that does not match the expected axis.
#include <gtest/gtest.h>

#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/hole_detector.hpp"
#include "synthetic_scene.hpp"

namespace samfov {
namespace {

CameraModel cam0() {
  return loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
}

/// Image polygon of a circle of radius r about (x, y) on the top face.
test::ImageOccluder discOnTop(const CameraModel& cam, const Eigen::Isometry3d& T_C_O, double x,
                              double y, double r, double value) {
  test::ImageOccluder occ;
  occ.value = value;
  for (int i = 0; i < 48; ++i) {
    const double t = 2.0 * M_PI * i / 48;
    Eigen::Vector2d uv;
    project(cam, T_C_O * Eigen::Vector3d(x + r * std::cos(t), y + r * std::sin(t), 0.0), &uv);
    occ.polygon.push_back(uv);
  }
  return occ;
}

/// Image polygon covering the box-frame rectangle [x0,x1] x [y0,y1] on the top face.
test::ImageOccluder patchOnTop(const CameraModel& cam, const Eigen::Isometry3d& T_C_O, double x0,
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

struct Views {
  CameraModel cam = cam0();
  Scene scene = loadScene(defaultScenePath());
  AprilTagDetector detector{AprilTagParams{}};
  Eigen::Isometry3d T_C_O = test::cameraLookingAtBox(1.2, 55 * M_PI / 180, 200 * M_PI / 180);
  Eigen::Isometry3d T_C_H = T_C_O * scene.T_O_H();

  GrayImage render(const std::vector<test::ImageOccluder>& occluders = {}) const {
    return test::renderBoxTop(cam, scene, T_C_O, occluders, 2.0);
  }
  BoxPose box(const GrayImage& image) {
    return estimateBoxPose(cam, scene, detector.detect(image.view()));
  }
  /// The arm over the hole (an occluder of the arm's grey), and a hole-like decoy (rim and dark
  /// mouth of the true size) on the free part of the top face.
  std::vector<test::ImageOccluder> hiddenHoleAndDecoy() const {
    return {patchOnTop(cam, T_C_O, -0.04, 0.04, -0.04, 0.04),
            discOnTop(cam, T_C_O, 0.0, 0.10, 0.5 * scene.hole_diameter_m + scene.hole_rim_width_m,
                      120.0),
            discOnTop(cam, T_C_O, 0.0, 0.10, 0.5 * scene.hole_diameter_m, 22.0)};
  }
  double error(const HoleDetection& hole) const {
    return (hole.center_C - T_C_H.translation()).norm();
  }
};

Views& views() {
  static Views v;
  return v;
}

TEST(HoleConsistency, StatusNames) {
  EXPECT_STREQ(toString(HoleStatus::kFound), "found");
  EXPECT_STREQ(toString(HoleStatus::kOccluded), "occluded");
  EXPECT_STREQ(toString(HoleStatus::kNotFound), "not_found");
  EXPECT_STREQ(toString(HoleStatus::kRejectedInconsistent), "rejected_inconsistent");
}

TEST(HoleConsistency, VisibleHoleWithABoxPoseIsFoundAtThePrediction) {
  Views& v = views();
  const GrayImage image = v.render();
  const BoxPose box = v.box(image);
  ASSERT_TRUE(box.ok());
  EXPECT_EQ(box.detected_quads.size(), 4u);
  const HoleDetection hole = detectHole(v.cam, v.scene, image.view(), &box);
  ASSERT_EQ(hole.status, HoleStatus::kFound) << hole.reason;
  EXPECT_TRUE(hole.found);
  EXPECT_TRUE(hole.reason.empty());
  EXPECT_EQ(hole.method, HoleMethod::kPredictedRoi);
  EXPECT_GT(hole.rim_seen_fraction, 0.95);
  EXPECT_LT(v.error(hole), 0.003);
  // The tolerance: the floor, 3 sigma of the predicted centre and the pose's rms.
  const HoleDetectorOptions defaults;
  EXPECT_GE(hole.center_tolerance_px, defaults.center_floor_px + box.rms_px - 1e-9);
  EXPECT_LT(hole.center_tolerance_px, 3.0);
  // On the top face: the centre lies on the plane of the box pose's top face.
  const Eigen::Vector3d n = box.T_C_O.linear().col(2);
  EXPECT_LT(std::abs(n.dot(hole.center_C - box.T_C_O.translation())), 1e-9);
  std::printf("[consistency] visible: %.3f mm, tolerance %.2f px, rim seen %.0f%%\n",
              1e3 * v.error(hole), hole.center_tolerance_px, 100 * hole.rim_seen_fraction);
}

TEST(HoleConsistency, WithABoxPoseAHiddenHoleIsOccludedNotADecoy) {
  Views& v = views();
  const GrayImage image = v.render(v.hiddenHoleAndDecoy());
  const BoxPose box = v.box(image);
  ASSERT_TRUE(box.ok());
  const HoleDetection hole = detectHole(v.cam, v.scene, image.view(), &box);
  EXPECT_EQ(hole.status, HoleStatus::kOccluded) << hole.reason;
  EXPECT_FALSE(hole.found);
  EXPECT_EQ(hole.method, HoleMethod::kPredictedRoi);
  EXPECT_LT(hole.rim_seen_fraction, 0.1);
  EXPECT_NE(hole.reason.find("not seen"), std::string::npos) << hole.reason;
  // The whole-image search (no box pose) takes the decoy for the hole, 10 cm from the truth: the
  // false hole a box pose must prevent.
  const HoleDetection direct = detectHole(v.cam, v.scene, image.view(), nullptr);
  ASSERT_TRUE(direct.found);
  EXPECT_EQ(direct.method, HoleMethod::kDirect);
  EXPECT_GT(v.error(direct), 0.05);
  std::printf(
      "[consistency] hidden + decoy: with the box '%s' (%s); without, the decoy %.1f mm off\n",
      toString(hole.status), hole.reason.c_str(), 1e3 * v.error(direct));
}

TEST(HoleConsistency, OcclusionMaskHint) {
  Views& v = views();
  const GrayImage image = v.render();
  const BoxPose box = v.box(image);
  ASSERT_TRUE(box.ok());
  // A mask over the predicted mouth (the caller knows the arm is there): occluded.
  const ImageEllipse pred = predictHoleEllipse(v.cam, v.scene, box.T_C_O);
  GrayImage mask = test::uniformImage(image.width, image.height, 0);
  for (int r = 0; r < mask.height; ++r) {
    for (int c = 0; c < mask.width; ++c) {
      if ((Eigen::Vector2d(c, r) - pred.center).norm() < pred.major_px)
        mask.pixels[r * mask.width + c] = 255;
    }
  }
  HoleDetectorOptions options;
  options.occlusion_mask = mask.view();
  const HoleDetection masked = detectHole(v.cam, v.scene, image.view(), &box, nullptr, options);
  EXPECT_EQ(masked.status, HoleStatus::kOccluded);
  EXPECT_NE(masked.reason.find("mask"), std::string::npos) << masked.reason;
  // A mask of another size is ignored.
  const GrayImage small = test::uniformImage(image.width / 2, image.height / 2, 255);
  options.occlusion_mask = small.view();
  EXPECT_EQ(detectHole(v.cam, v.scene, image.view(), &box, nullptr, options).status,
            HoleStatus::kFound);
}

TEST(HoleConsistency, CentreToleranceFollowsThePoseUncertainty) {
  Views& v = views();
  const GrayImage image = v.render();
  const BoxPose box = v.box(image);
  ASSERT_TRUE(box.ok());
  const HoleDetection base = detectHole(v.cam, v.scene, image.view(), &box);
  ASSERT_TRUE(base.found);
  // A pose 4 mm off along the top face (about 3 px here): the mouth is not where it says.
  BoxPose shifted = box;
  shifted.T_C_O = box.T_C_O * Eigen::Translation3d(0.004, 0.0, 0.0);
  const HoleDetection off = detectHole(v.cam, v.scene, image.view(), &shifted);
  EXPECT_FALSE(off.found) << "tolerance " << off.center_tolerance_px;
  EXPECT_NE(off.status, HoleStatus::kFound);
  // The same pose with a covariance that admits a 4 mm error (sigma 3 mm): found, and the
  // tolerance is capped at max_center_offset_m at the hole's range.
  BoxPose uncertain = shifted;
  uncertain.covariance.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * 0.003 * 0.003;
  const HoleDetection admitted = detectHole(v.cam, v.scene, image.view(), &uncertain);
  EXPECT_TRUE(admitted.found) << admitted.reason;
  EXPECT_GT(admitted.center_tolerance_px, 2.0 * base.center_tolerance_px);
  const HoleDetectorOptions defaults;
  const double cap_px = defaults.max_center_offset_m * std::sqrt(v.cam.fx * v.cam.fy) /
                        (uncertain.T_C_O * v.scene.T_O_H()).translation().z();
  EXPECT_NEAR(admitted.center_tolerance_px, cap_px, 1e-9);
  EXPECT_LT(v.error(admitted), 0.003);  // the centre is measured, not the prediction
  std::printf(
      "[consistency] 4 mm pose error: '%s' (%s); with sigma 3 mm found, %.3f mm, "
      "tolerance %.2f px (was %.2f)\n",
      toString(off.status), off.reason.c_str(), 1e3 * v.error(admitted),
      admitted.center_tolerance_px, base.center_tolerance_px);
}

TEST(HoleConsistency, AHoleOfAnotherSizeIsRejected) {
  Views& v = views();
  const GrayImage image = v.render();
  const BoxPose box = v.box(image);
  ASSERT_TRUE(box.ok());
  // The detector expects a 24 mm mouth where the box has a 30 mm one: the edge is found near the
  // predicted one, the size check rejects it.
  Scene smaller = v.scene;
  smaller.hole_diameter_m = 0.024;
  const HoleDetection hole = detectHole(v.cam, smaller, image.view(), &box);
  EXPECT_EQ(hole.status, HoleStatus::kRejectedInconsistent) << hole.reason;
  EXPECT_NE(hole.reason.find("size"), std::string::npos) << hole.reason;
  // A 40 mm mouth expected: its predicted edge lies on the rim's outer edge, where the dark side
  // is the grey rim, not the mouth: nothing is taken for the mouth's edge.
  Scene bigger = v.scene;
  bigger.hole_diameter_m = 0.040;
  const HoleDetection big = detectHole(v.cam, bigger, image.view(), &box);
  EXPECT_FALSE(big.found) << big.reason;
  std::printf("[consistency] 24 mm expected: '%s' (%s); 40 mm expected: '%s' (%s)\n",
              toString(hole.status), hole.reason.c_str(), toString(big.status), big.reason.c_str());
}

TEST(HoleConsistency, OutOfViewIsNotFound) {
  Views& v = views();
  const GrayImage image = v.render();
  BoxPose box = v.box(image);
  ASSERT_TRUE(box.ok());
  box.T_C_O = Eigen::Translation3d(2.0, 0.0, 0.0) * box.T_C_O;  // predicted far to the right
  const HoleDetection hole = detectHole(v.cam, v.scene, image.view(), &box);
  EXPECT_EQ(hole.status, HoleStatus::kNotFound);
  EXPECT_NE(hole.reason.find("out of view"), std::string::npos) << hole.reason;
}

TEST(HoleConsistency, DirectSearchRejectsABlobOnATag) {
  Views& v = views();
  // The hole hidden, a hole-like blob painted on tag 0, and no box pose (e.g. the tags seen are
  // not trusted): a blob on a detected tag is no hole.
  const double rim = 0.5 * v.scene.hole_diameter_m + v.scene.hole_rim_width_m;
  const GrayImage image =
      v.render({patchOnTop(v.cam, v.T_C_O, -0.04, 0.04, -0.04, 0.04),
                discOnTop(v.cam, v.T_C_O, 0.125, 0.085, rim, 230.0),
                discOnTop(v.cam, v.T_C_O, 0.125, 0.085, 0.5 * v.scene.hole_diameter_m, 22.0)});
  const auto detections = v.detector.detect(image.view());
  ASSERT_EQ(detections.size(), 3u);  // tag 0 is spoilt by the blob
  // Without the tag quads the blob is taken for the hole, 15 cm from it.
  const HoleDetection plain = detectHole(v.cam, v.scene, image.view(), nullptr);
  ASSERT_TRUE(plain.found);
  EXPECT_GT(v.error(plain), 0.1);
  // With the quads of the detected tags and the blob's tag among them it is rejected.
  HoleDetectorOptions options;
  for (const TagDetection& d : detections) options.tag_quads.push_back(d.corners);
  const TagMarker* tag0 = v.scene.findTag(0);
  std::array<Eigen::Vector2d, 4> quad0;
  const double h = 0.5 * tag0->size_m;
  const Eigen::Vector3d corners[4] = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  for (int k = 0; k < 4; ++k) project(v.cam, v.T_C_O * tag0->T_O_tag * corners[k], &quad0[k]);
  options.tag_quads.push_back(quad0);
  const HoleDetection hole = detectHole(v.cam, v.scene, image.view(), nullptr, nullptr, options);
  EXPECT_FALSE(hole.found) << v.error(hole);
  EXPECT_EQ(hole.status, HoleStatus::kRejectedInconsistent);
  EXPECT_NE(hole.reason.find("tag"), std::string::npos) << hole.reason;
  // The same through BoxPose::detected_quads (a box pose that is not ok).
  BoxPose no_tags;
  no_tags.status = BoxPoseStatus::kNoTags;
  no_tags.detected_quads = options.tag_quads;
  EXPECT_FALSE(detectHole(v.cam, v.scene, image.view(), &no_tags).found);
  std::printf(
      "[consistency] blob on a tag, no box pose: without the quads found %.1f mm off; "
      "with them '%s' (%s)\n",
      1e3 * v.error(plain), toString(hole.status), hole.reason.c_str());
}

TEST(HoleConsistency, DirectSearchRangeAndTiltMustBePlausible) {
  Views& v = views();
  // Every tag hidden, the hole visible: the direct search finds it ...
  const GrayImage image = v.render({patchOnTop(v.cam, v.T_C_O, 0.06, 0.21, -0.16, 0.16),
                                    patchOnTop(v.cam, v.T_C_O, -0.21, -0.06, -0.16, 0.16)});
  const Eigen::Vector3d up_C = v.T_C_O.linear().col(2);
  const HoleDetection hole = detectHole(v.cam, v.scene, image.view(), nullptr, &up_C);
  ASSERT_EQ(hole.status, HoleStatus::kFound) << hole.reason;
  EXPECT_EQ(hole.method, HoleMethod::kDirect);
  EXPECT_LT(v.error(hole), 0.02);
  EXPECT_NEAR(hole.range_m, v.T_C_H.translation().norm(), 0.02);
  // ... but not beyond the range limits ...
  HoleDetectorOptions near;
  near.max_range_m = 0.8;
  const HoleDetection too_far = detectHole(v.cam, v.scene, image.view(), nullptr, &up_C, near);
  EXPECT_EQ(too_far.status, HoleStatus::kRejectedInconsistent);
  EXPECT_NE(too_far.reason.find("range"), std::string::npos) << too_far.reason;
  HoleDetectorOptions far;
  far.min_range_m = 2.0;
  EXPECT_EQ(detectHole(v.cam, v.scene, image.view(), nullptr, &up_C, far).status,
            HoleStatus::kRejectedInconsistent);
  // ... nor with an expected axis its foreshortening does not fit (the axis 50 deg off), nor one
  // that faces away.
  const Eigen::Vector3d view_C = -v.T_C_H.translation().normalized();
  const Eigen::Vector3d side = view_C.cross(up_C).normalized();
  const Eigen::Vector3d tilted = Eigen::AngleAxisd(50 * M_PI / 180, side) * up_C;
  const HoleDetection wrong_tilt = detectHole(v.cam, v.scene, image.view(), nullptr, &tilted);
  EXPECT_FALSE(wrong_tilt.found);
  const Eigen::Vector3d down_C = -up_C;
  EXPECT_FALSE(detectHole(v.cam, v.scene, image.view(), nullptr, &down_C).found);
  std::printf(
      "[consistency] direct: found %.2f mm off at %.3f m; max range 0.8 m: %s; axis 50 deg "
      "off: %s (%s)\n",
      1e3 * v.error(hole), hole.range_m, too_far.reason.c_str(), toString(wrong_tilt.status),
      wrong_tilt.reason.c_str());
}

}  // namespace
}  // namespace samfov
