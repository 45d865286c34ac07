// The workspace render: labels and depth agree with the scene's geometry, the tags decode with
// libapriltag at their true corners, the arm occludes what lies behind it, and noise is seeded.
#include <gtest/gtest.h>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <cmath>
#include <map>
#include <set>

#include "render_test_util.hpp"
#include "samfov/core/error.hpp"
#include "samfov/model/inverse_kinematics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"

namespace samfov {
namespace {

using test::projectWithOpenCv;
using test::testCamera;

VectorN defaultStartQ() {
  VectorN q;
  q << 0, 0, -16.2, 0, 68.3, 0, 84.5, 0;
  return q * M_PI / 180.0;
}

class SceneRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = loadUrdf(defaultUrdfPath());
    scene_ = loadScene(defaultScenePath());
    SAMFOV_REQUIRE_RENDER(renderer_ = std::make_unique<SceneRenderer>(model_, scene_));
  }
  // Looking straight down from `height_m` above the box's top-face centre; image x along W's x.
  Eigen::Isometry3d topView(double height_m) const {
    Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
    T_W_C.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    T_W_C.translation() = scene_.T_W_O.translation() + Eigen::Vector3d(0, 0, height_m);
    return T_W_C;
  }
  // Pixel nearest to the projection of p_W (pinhole camera), or false if outside the image.
  static bool pixelOf(const CameraModel& cam, const Eigen::Isometry3d& T_C_W,
                      const Eigen::Vector3d& p_W, bool distorted, int* u, int* v) {
    const Eigen::Vector3d p_C = T_C_W * p_W;
    if (p_C.z() <= 0.0) return false;
    const cv::Point2d uv = projectWithOpenCv(cam, p_C, distorted);
    *u = static_cast<int>(std::lround(uv.x));
    *v = static_cast<int>(std::lround(uv.y));
    return *u >= 0 && *v >= 0 && *u < cam.width && *v < cam.height;
  }

  RobotModel model_;
  Scene scene_;
  std::unique_ptr<SceneRenderer> renderer_;
};

TEST_F(SceneRenderTest, LabelsAndDepthFollowTheSceneGeometry) {
  ASSERT_TRUE(renderer_);
  for (const bool distorted : {false, true}) {
    const CameraModel cam = testCamera(distorted);
    const double height = 0.9;
    const Eigen::Isometry3d T_W_C = topView(height);
    const double camera_z = T_W_C.translation().z();
    RenderOptions options;
    options.distort = distorted;
    options.draw_robot = false;
    RenderResult r;
    SAMFOV_REQUIRE_RENDER(r = renderer_->render(cam, T_W_C, defaultStartQ(), options));
    const Eigen::Isometry3d T_C_W = T_W_C.inverse();
    EXPECT_TRUE(r.T_C_W.isApprox(T_C_W, 1e-12));
    int u, v;
    // Hole: the pixel on its axis sees the bottom, depth_of_bottom below the camera.
    const Eigen::Isometry3d T_W_H = scene_.T_W_H();
    ASSERT_TRUE(pixelOf(cam, T_C_W, T_W_H.translation(), distorted, &u, &v));
    EXPECT_EQ(r.labelAt(u, v), kLabelHole);
    EXPECT_NEAR(r.depthAt(u, v), camera_z - (T_W_H.translation().z() - scene_.hole_depth_m), 1e-4);
    EXPECT_LT(r.grayAt(u, v), 30);
    // Rim: mid-ring.
    const double r_mid = 0.5 * scene_.hole_diameter_m + 0.5 * scene_.hole_rim_width_m;
    for (int k = 0; k < 8; ++k) {
      const double a = 2.0 * M_PI * k / 8;
      const Eigen::Vector3d p_W =
          T_W_H * Eigen::Vector3d(r_mid * std::cos(a), r_mid * std::sin(a), 0);
      ASSERT_TRUE(pixelOf(cam, T_C_W, p_W, distorted, &u, &v));
      EXPECT_EQ(r.labelAt(u, v), kLabelHoleRim) << "rim point " << k;
      EXPECT_NEAR(r.depthAt(u, v), camera_z - T_W_H.translation().z(), 1e-4);
    }
    // Tags: the centre is labelled with the id; the quiet zone belongs to the box and is white,
    // the black border is dark.
    for (const TagMarker& tag : scene_.tags) {
      const Eigen::Isometry3d T_W_tag = scene_.T_W_O * tag.T_O_tag;
      ASSERT_TRUE(pixelOf(cam, T_C_W, T_W_tag.translation(), distorted, &u, &v));
      EXPECT_EQ(r.labelAt(u, v), kLabelTagBase + tag.id);
      EXPECT_TRUE(r.T_C_tag.at(tag.id).isApprox(T_C_W * T_W_tag, 1e-12));
      const double s = tag.size_m;
      ASSERT_TRUE(pixelOf(cam, T_C_W, T_W_tag * Eigen::Vector3d(0.5 * s + 0.0625 * s, 0, 0),
                          distorted, &u, &v));
      EXPECT_EQ(r.labelAt(u, v), kLabelBox) << "quiet zone of tag " << tag.id;
      EXPECT_GT(r.grayAt(u, v), 180) << "quiet zone of tag " << tag.id;
      ASSERT_TRUE(pixelOf(cam, T_C_W, T_W_tag * Eigen::Vector3d(0.5 * s - 0.0625 * s, 0, 0),
                          distorted, &u, &v));
      EXPECT_EQ(r.labelAt(u, v), kLabelTagBase + tag.id);
      EXPECT_LT(r.grayAt(u, v), 40) << "black border of tag " << tag.id;
    }
    // Floor beside the box.
    const Eigen::Vector3d floor_W =
        scene_.T_W_O * Eigen::Vector3d(0.0, 0.5 * scene_.box_size_m.y() + 0.1, 0.0);
    const Eigen::Vector3d on_floor(floor_W.x(), floor_W.y(), scene_.floor_z_m);
    ASSERT_TRUE(pixelOf(cam, T_C_W, on_floor, distorted, &u, &v));
    EXPECT_EQ(r.labelAt(u, v), kLabelFloor);
    EXPECT_NEAR(r.depthAt(u, v), camera_z - scene_.floor_z_m, 1e-4);
    // Box top face between the tags.
    const Eigen::Vector3d top_W = scene_.T_W_O * Eigen::Vector3d(0.0, 0.1, 0.0);
    ASSERT_TRUE(pixelOf(cam, T_C_W, top_W, distorted, &u, &v));
    EXPECT_EQ(r.labelAt(u, v), kLabelBox);
  }
}

TEST_F(SceneRenderTest, TagsDecodeWithLibapriltagAtTheirTrueCorners) {
  ASSERT_TRUE(renderer_);
  ASSERT_EQ(scene_.family, "tag36h11");
  const CameraModel cam = testCamera(false);
  RenderOptions options;
  options.draw_robot = false;
  RenderResult r;
  SAMFOV_REQUIRE_RENDER(r = renderer_->render(cam, topView(0.8), defaultStartQ(), options));
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* detector = apriltag_detector_create();
  apriltag_detector_add_family(detector, family);
  detector->quad_decimate = 1.0f;
  detector->refine_edges = true;
  image_u8_t image{r.width, r.height, r.width, r.gray.data()};
  zarray_t* detections = apriltag_detector_detect(detector, &image);
  std::set<int> ids;
  double max_error = 0.0;
  Eigen::Vector2d mean_offset = Eigen::Vector2d::Zero();
  int corners = 0;
  for (int i = 0; i < zarray_size(detections); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(detections, i, &det);
    ids.insert(det->id);
    const TagMarker* tag = scene_.findTag(det->id);
    ASSERT_NE(tag, nullptr) << "decoded an id that is not in the scene: " << det->id;
    const std::array<Eigen::Vector3d, 4> p_tag = tagCornersInTag(tag->size_m);
    for (int c = 0; c < 4; ++c) {
      const cv::Point2d truth = projectWithOpenCv(cam, r.T_C_tag.at(det->id) * p_tag[c], false);
      const Eigen::Vector2d offset(det->p[c][0] - truth.x, det->p[c][1] - truth.y);
      max_error = std::max(max_error, offset.norm());
      mean_offset += offset;
      ++corners;
    }
  }
  apriltag_detections_destroy(detections);
  apriltag_detector_destroy(detector);
  tag36h11_destroy(family);
  EXPECT_EQ(ids, (std::set<int>{0, 1, 2, 3}));
  // Loose: libapriltag's pixel convention may differ from OpenCV's by half a pixel (the
  // perception tests pin it down); a wrong corner order or a mirrored tag is off by tens of px.
  EXPECT_LT(max_error, 0.8);
  if (corners > 0) mean_offset /= corners;
  std::printf(
      "[ figures  ] libapriltag corners minus true projection: mean (%.3f, %.3f) px, "
      "max |.| %.3f px over %d corners\n",
      mean_offset.x(), mean_offset.y(), max_error, corners);
}

TEST_F(SceneRenderTest, TheArmIsDrawnWhereItsCapsulesProjectAndHidesWhatIsBehind) {
  ASSERT_TRUE(renderer_);
  const CameraModel cam =
      loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
  const VectorN q = defaultStartQ();
  RobotData data;
  forwardKinematics(model_, data, q);
  const Eigen::Isometry3d T_W_C = framePose(model_, data, model_.platform_frame) * cam.T_mount_C;
  const Eigen::Isometry3d T_C_W = T_W_C.inverse();
  RenderOptions options;
  RenderResult with_arm, without_arm;
  SAMFOV_REQUIRE_RENDER(with_arm = renderer_->render(cam, T_W_C, q, options));
  options.draw_robot = false;
  SAMFOV_REQUIRE_RENDER(without_arm = renderer_->render(cam, T_W_C, q, options));
  int checked = 0;
  for (const Capsule& capsule : model_.capsules) {
    const Eigen::Isometry3d T_W_capsule =
        (capsule.body >= 0 ? data.T_W_body[capsule.body] : Eigen::Isometry3d::Identity()) *
        capsule.T_body_capsule;
    const Eigen::Vector3d centre_W = T_W_capsule.translation();
    int u, v;
    if (!pixelOf(cam, T_C_W, centre_W, true, &u, &v)) continue;
    ++checked;
    const std::uint16_t label = with_arm.labelAt(u, v);
    EXPECT_TRUE(label == kLabelArm || label == kLabelPeg)
        << capsule.link_name << " at pixel " << u << "," << v << " has label " << label;
    const double centre_depth = (T_C_W * centre_W).z();
    // The visible surface is in front of the capsule's axis (or another link is in front).
    EXPECT_LE(with_arm.depthAt(u, v), centre_depth + 1e-4) << capsule.link_name;
    EXPECT_GE(with_arm.depthAt(u, v), 0.01) << capsule.link_name;
    // Without the robot the same pixel sees something farther away.
    EXPECT_GT(without_arm.depthAt(u, v), with_arm.depthAt(u, v)) << capsule.link_name;
    EXPECT_FALSE(without_arm.labelAt(u, v) == kLabelArm || without_arm.labelAt(u, v) == kLabelPeg);
  }
  EXPECT_GE(checked, 3) << "too few capsules in cam0's view to test occlusion";
}

// The premise of the field-of-view optimisation on the default scene: at the default start
// configuration the arm hides the hole from cam0, and a base yaw with the arm reconfigured to keep
// the end effector in place (inverse kinematics with the yaw locked: the self-motion the
// secondary task excites) reveals the hole and whole markers.
TEST_F(SceneRenderTest, DefaultStartHidesTheHoleFromCam0AndAYawRevealsIt) {
  ASSERT_TRUE(renderer_);
  const CameraModel cam =
      loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
  auto countLabels = [&](const VectorN& q, bool robot,
                         std::map<std::uint16_t, long>* counts) -> Eigen::Vector3d {
    RobotData data;
    forwardKinematics(model_, data, q);
    const Eigen::Isometry3d T_W_C = framePose(model_, data, model_.platform_frame) * cam.T_mount_C;
    RenderOptions options;
    options.draw_robot = robot;
    const RenderResult r = renderer_->render(cam, T_W_C, q, options);  // throws: test fails
    counts->clear();
    for (std::uint16_t label : r.labels) ++(*counts)[label];
    return framePose(model_, data, model_.ee_frame).translation();
  };
  const VectorN q0 = defaultStartQ();
  VectorN q_yaw = q0;
  {
    RobotData data;
    forwardKinematics(model_, data, q0);
    IkOptions ik;
    ik.locked[0] = true;
    q_yaw[0] = 90.0 * M_PI / 180.0;
    const IkResult r = solveFramePoseIk(model_, data, model_.ee_frame,
                                        framePose(model_, data, model_.ee_frame), q_yaw, ik);
    ASSERT_EQ(r.status, IkStatus::kConverged);
    q_yaw = r.q;
  }
  std::map<std::uint16_t, long> start, start_bare, yawed, yawed_bare;
  const Eigen::Vector3d p0 = countLabels(q0, true, &start);
  countLabels(q0, false, &start_bare);
  const Eigen::Vector3d p1 = countLabels(q_yaw, true, &yawed);
  countLabels(q_yaw, false, &yawed_bare);
  EXPECT_LT((p1 - p0).norm(), 1e-9) << "the yawed configuration moved the end effector";
  EXPECT_EQ(start[kLabelHole], 0) << "at the start the arm should hide the hole from cam0";
  EXPECT_GT(start_bare[kLabelHole], 100) << "without the arm cam0 should see the hole";
  EXPECT_GT(yawed[kLabelHole], 100) << "after the yaw cam0 should see the hole";
  int whole_tags = 0;
  for (const TagMarker& tag : scene_.tags) {
    const std::uint16_t label = static_cast<std::uint16_t>(kLabelTagBase + tag.id);
    if (yawed[label] > 1000 && yawed[label] == yawed_bare[label]) ++whole_tags;
  }
  EXPECT_GE(whole_tags, 1) << "after the yaw at least one marker should be wholly visible";
  std::printf(
      "[ figures  ] cam0 hole pixels: start %ld (without the arm %ld), yaw 90 deg %ld; "
      "whole tags after the yaw: %d\n",
      start[kLabelHole], start_bare[kLabelHole], yawed[kLabelHole], whole_tags);
}

TEST_F(SceneRenderTest, NoiseIsDeterministicForASeed) {
  ASSERT_TRUE(renderer_);
  const CameraModel cam = testCamera(true);
  RenderOptions options;
  options.noise_std = 2.0;
  options.seed = 11;
  RenderResult a, b, c;
  SAMFOV_REQUIRE_RENDER(a = renderer_->render(cam, topView(1.0), defaultStartQ(), options));
  SAMFOV_REQUIRE_RENDER(b = renderer_->render(cam, topView(1.0), defaultStartQ(), options));
  options.seed = 12;
  SAMFOV_REQUIRE_RENDER(c = renderer_->render(cam, topView(1.0), defaultStartQ(), options));
  EXPECT_EQ(a.gray, b.gray);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_NE(a.gray, c.gray);
  EXPECT_EQ(a.labels, c.labels);
}

TEST_F(SceneRenderTest, BadInputThrowsSamfovError) {
  ASSERT_TRUE(renderer_);
  CameraModel cam = testCamera(false);
  cam.height = -3;
  EXPECT_THROW(renderer_->render(cam, topView(1.0), defaultStartQ()), Error);
  cam = testCamera(false);
  VectorN q = defaultStartQ();
  q[2] = std::nan("");
  EXPECT_THROW(renderer_->render(cam, topView(1.0), q), Error);
  Scene bad = scene_;
  bad.family = "tagNope";
  EXPECT_THROW(SceneRenderer(model_, bad), Error);
  bad = scene_;
  bad.tags[0].id = 100000;
  EXPECT_THROW(SceneRenderer(model_, bad), Error);
}

}  // namespace
}  // namespace samfov
