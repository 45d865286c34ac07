// The paper's problem (c): where the stick's right and up move the tool in cam0's image. Over a
// sweep of the base yaw (the arm reconfigured to hold the tool, as the FoV optimizer predicts
// it), the `camera` frame keeps the two image directions within 5 deg of orthogonal and never
// mirrors them; the `world` frame drifts (the figure is printed for the README).
#include <gtest/gtest.h>

#include <cstdio>

#include "samfov/fov/arm_predictor.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/teleop/operator_frame.hpp"

namespace samfov::teleop {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct SweepStats {
  double min_angle = 180.0, max_angle = 0.0, max_up_error = 0.0;
  int mirrored = 0, valid = 0, samples = 0;
};

SweepStats sweep(JoystickFrame frame) {
  const RobotModel model = loadUrdf(defaultUrdfPath());
  const CameraModel cam0 = loadCameraCalibration(SAMFOV_SOURCE_DIR "/calib/cam0.yaml");
  VectorN q0;
  q0 << 0, 0, -16.2, 0, 68.3, 0, 84.5, 0;  // the shipped missions' start
  q0 *= kDeg;
  fov::ArmPredictor predictor(model);
  predictor.reset(q0);
  RobotData data;
  SweepStats s;
  VectorN q_prev = q0;
  for (double psi_deg = -60.0; psi_deg <= 120.0 + 1e-9; psi_deg += 5.0) {
    const fov::ArmPrediction p = predictor.predictFrom(q_prev, psi_deg * kDeg);
    if (!p.ok()) continue;
    q_prev = p.q;
    ++s.samples;
    forwardKinematics(model, data, p.q);
    const Eigen::Isometry3d T_W_E = framePose(model, data, model.ee_frame);
    const Eigen::Isometry3d T_W_C = cameraPoseInWorld(model, data, p.q, cam0);
    const Eigen::Matrix3d R_W_P = framePose(model, data, model.platform_frame).linear();
    const Eigen::Matrix3d F = operatorAxesInWorld(frame, R_W_P, T_W_C);
    EXPECT_NEAR(F.determinant(), 1.0, 1e-12);  // right-handed, orthonormal
    EXPECT_LT((F.transpose() * F - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    const StickImageDirections d = stickImageDirections(cam0, T_W_C, T_W_E.translation(), F);
    if (!d.valid) continue;
    ++s.valid;
    s.min_angle = std::min(s.min_angle, d.angle_deg);
    s.max_angle = std::max(s.max_angle, d.angle_deg);
    s.max_up_error = std::max(s.max_up_error, std::abs(d.up_error_deg));
    if (d.mirrored) ++s.mirrored;
  }
  return s;
}

TEST(StickDirections, CameraFrameStaysOrthogonalOverAYawSweep) {
  const SweepStats s = sweep(JoystickFrame::kCamera);
  std::printf(
      "camera frame: %d yaws, angle %.2f..%.2f deg, up off image-up by <= %.2f deg, "
      "mirrored %d\n",
      s.valid, s.min_angle, s.max_angle, s.max_up_error, s.mirrored);
  ASSERT_GE(s.valid, 30);
  EXPECT_EQ(s.valid, s.samples);  // the tool stays in front of cam0
  EXPECT_GE(s.min_angle, 85.0);
  EXPECT_LE(s.max_angle, 95.0);
  EXPECT_EQ(s.mirrored, 0);
  EXPECT_LE(s.max_up_error, 5.0);
}

TEST(StickDirections, WorldFrameDriftsWithTheYaw) {
  const SweepStats s = sweep(JoystickFrame::kWorld);
  std::printf(
      "world frame: %d yaws, angle %.2f..%.2f deg, up off image-up by <= %.2f deg, "
      "mirrored %d\n",
      s.valid, s.min_angle, s.max_angle, s.max_up_error, s.mirrored);
  ASSERT_GE(s.valid, 30);
  // The reason the camera frame exists: the world's axes turn in the image as the base turns.
  EXPECT_GT(s.max_up_error, 45.0);
}

}  // namespace
}  // namespace samfov::teleop
