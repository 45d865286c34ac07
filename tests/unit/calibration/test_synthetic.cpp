// Synthetic calibration: views of targets at known poses rendered by the render module (EGL),
// from both default cameras (calib/cam0.yaml, calib/cam1.yaml). Intrinsics first, then the
// extrinsics with the calibrated intrinsics, against the truth used for rendering.
#include <gtest/gtest.h>

#include <cstdio>

#include "samfov/calibration/hand_eye_calibration.hpp"
#include "samfov/calibration/intrinsic_calibration.hpp"
#include "samfov/core/rotation.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov {
namespace {

constexpr double kDeg = M_PI / 180.0;

PlanarTexture toPlanar(const TargetTexture& t) {
  PlanarTexture p;
  p.width = t.width;
  p.height = t.height;
  p.gray = t.gray;
  p.width_m = t.widthM();
  p.height_m = t.heightM();
  p.background = 90;
  return p;
}

/// Target poses in the camera: the target centre at `centre` (camera frame), tilted about the
/// camera's x and y and rolled about its z.
std::vector<Eigen::Isometry3d> viewPoses(const CalibrationTarget& target, double distance) {
  Eigen::Vector3d c_T = Eigen::Vector3d::Zero();
  for (const auto& p : target.points()) c_T += p;
  c_T /= static_cast<double>(target.pointCount());
  struct V {
    double ax, ay, az, dx, dy, dz;
  };
  const V v[] = {{0, 0, 0, 0, 0, 0},
                 {25, 0, 5, 0.0, 0.03, 0.05},
                 {-25, 0, -5, 0.0, -0.03, 0},
                 {0, 28, 10, -0.04, 0, 0.05},
                 {0, -28, -10, 0.04, 0, 0},
                 {18, 18, 30, 0.03, 0.02, 0.1},
                 {-18, 20, -25, -0.03, 0.03, 0},
                 {20, -18, 60, 0.03, -0.02, 0.1},
                 {-20, -20, -45, -0.02, -0.03, 0.05},
                 {8, -30, 90, 0.0, 0.0, 0.15},
                 {30, 10, -80, 0.02, 0.0, 0.1},
                 {-10, 30, 170, -0.02, 0.02, 0.05}};
  std::vector<Eigen::Isometry3d> poses;
  for (const V& s : v) {
    const Eigen::Matrix3d R = rotationFromRpy(s.ax * kDeg, s.ay * kDeg, s.az * kDeg);
    const Eigen::Vector3d centre(s.dx * distance, s.dy * distance, distance * (1.0 + s.dz));
    poses.push_back(makePose(R, centre - R * c_T));
  }
  return poses;
}

struct Rendered {
  std::vector<CalibrationView> views;
};

std::vector<CalibrationView> renderViews(const CameraModel& cam, const CalibrationTarget& target,
                                         const TargetTexture& texture,
                                         const std::vector<Eigen::Isometry3d>& T_C_T) {
  const PlanarTexture planar = toPlanar(texture);
  TargetDetectorOptions detector_options;
  detector_options.subpixel_half_window = 0;  // adaptive
  TargetDetector detector(target, detector_options);
  RenderOptions options;
  options.noise_std = 1.0;
  options.supersample = 3;
  std::vector<CalibrationView> views;
  for (std::size_t i = 0; i < T_C_T.size(); ++i) {
    options.seed = i + 1;
    const RenderResult r =
        renderPlanarTarget(cam, T_C_T[i] * texture.T_texture_target.inverse(), planar, options);
    GrayImage image;
    image.width = r.width;
    image.height = r.height;
    image.pixels = r.gray;
    CalibrationView v;
    v.name = cam.name + "_view" + std::to_string(i);
    v.observation = detector.detect(image.view());
    views.push_back(v);
  }
  return views;
}

void expectIntrinsicsWithin(const CameraModel& truth, const CameraModel& est, double rel) {
  std::printf("  truth fx %.3f fy %.3f cx %.3f cy %.3f k1 %.4f k2 %.4f\n", truth.fx, truth.fy,
              truth.cx, truth.cy, truth.distortion[0], truth.distortion[1]);
  std::printf(
      "  est   fx %.3f fy %.3f cx %.3f cy %.3f k1 %.4f k2 %.4f (errors %.3f%% %.3f%% "
      "%.3f%% %.3f%%)\n",
      est.fx, est.fy, est.cx, est.cy, est.distortion[0], est.distortion[1],
      100 * std::abs(est.fx / truth.fx - 1), 100 * std::abs(est.fy / truth.fy - 1),
      100 * std::abs(est.cx / truth.cx - 1), 100 * std::abs(est.cy / truth.cy - 1));
  EXPECT_NEAR(est.fx, truth.fx, rel * truth.fx);
  EXPECT_NEAR(est.fy, truth.fy, rel * truth.fy);
  EXPECT_NEAR(est.cx, truth.cx, rel * truth.cx);
  EXPECT_NEAR(est.cy, truth.cy, rel * truth.cy);
}

void expectPoseWithin(const Eigen::Isometry3d& truth, const Eigen::Isometry3d& est, double mm,
                      double deg) {
  const double dt = (truth.translation() - est.translation()).norm();
  const double dr = rotationAngle(truth.linear().transpose() * est.linear()) / kDeg;
  std::printf("  extrinsics error %.3f mm %.4f deg\n", dt * 1e3, dr);
  EXPECT_LT(dt, mm * 1e-3);
  EXPECT_LT(dr, deg);
}

// cam1 (640x480) on the flange looking at a 9x6 chessboard fixed in the base.
TEST(CalibrationSynthetic, HandEyeCam1Chessboard) {
  CameraModel cam = loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam1.yaml");
  cam.name = "cam1";
  const Eigen::Isometry3d T_F_C = cam.T_mount_C;
  const CalibrationTarget board =
      parseCalibrationTarget("{type: chessboard, rows: 6, cols: 9, square_m: 0.03}", "board");
  const TargetTexture texture = makeTargetTexture(board, 0.0005, 0.03);
  const std::vector<Eigen::Isometry3d> T_C_T = viewPoses(board, 0.55);
  const std::vector<CalibrationView> views = renderViews(cam, board, texture, T_C_T);

  IntrinsicOptions intrinsic_options;
  intrinsic_options.refine = true;
  const IntrinsicResult intrinsics = calibrateIntrinsics(board, views, intrinsic_options);
  std::printf("cam1 intrinsics: %d views, RMS %.4f px\n", intrinsics.used_views, intrinsics.rms_px);
  EXPECT_GE(intrinsics.used_views, 10);
  expectIntrinsicsWithin(cam, intrinsics.camera, 0.005);

  const Eigen::Isometry3d T_B_T =
      makePose(rotationFromRpy(M_PI, 0.0, 0.3), Eigen::Vector3d(0.6, 0.1, -0.4));
  std::vector<HandEyeView> he;
  for (std::size_t i = 0; i < views.size(); ++i) {
    HandEyeView v;
    v.name = views[i].name;
    v.observation = views[i].observation;
    v.T_B_H = T_B_T * T_C_T[i].inverse() * T_F_C.inverse();  // T_B_F
    he.push_back(v);
  }
  const HandEyeResult result = calibrateHandEye(board, intrinsics.camera, he);
  std::printf("cam1 hand-eye: RMS %.4f px, 3-sigma %.3f mm %.4f deg\n", result.rms_px,
              3e3 * result.X_sigma.tail<3>().norm(), 3 * result.X_sigma.head<3>().norm() / kDeg);
  expectPoseWithin(T_F_C, result.X, 1.0, 0.1);
  expectPoseWithin(T_B_T, result.Y, 1.0, 0.1);
}

// cam0 (1280x960) on the platform watching a 6x6 AprilTag grid carried by the end effector.
TEST(CalibrationSynthetic, EyeToHandCam0AprilGrid) {
  CameraModel cam = loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
  cam.name = "cam0";
  const Eigen::Isometry3d T_B_C = cam.T_mount_C;
  const CalibrationTarget grid = parseCalibrationTarget(
      "{type: aprilgrid, rows: 6, cols: 6, tag_size_m: 0.04, spacing_ratio: 0.3, first_id: 0}",
      "grid");
  const TargetTexture texture = makeTargetTexture(grid, 0.0005, 0.02);
  const std::vector<Eigen::Isometry3d> T_C_T = viewPoses(grid, 0.8);
  const std::vector<CalibrationView> views = renderViews(cam, grid, texture, T_C_T);

  IntrinsicOptions intrinsic_options;
  intrinsic_options.refine = true;
  const IntrinsicResult intrinsics = calibrateIntrinsics(grid, views, intrinsic_options);
  std::printf("cam0 intrinsics: %d views, RMS %.4f px\n", intrinsics.used_views, intrinsics.rms_px);
  EXPECT_GE(intrinsics.used_views, 10);
  expectIntrinsicsWithin(cam, intrinsics.camera, 0.005);

  const Eigen::Isometry3d T_E_T =
      makePose(rotationFromRpy(0.0, 0.0, 0.5), Eigen::Vector3d(-0.2, -0.2, 0.05));
  std::vector<HandEyeView> he;
  for (std::size_t i = 0; i < views.size(); ++i) {
    HandEyeView v;
    v.name = views[i].name;
    v.observation = views[i].observation;
    v.T_B_H = T_B_C * T_C_T[i] * T_E_T.inverse();  // T_B_E
    he.push_back(v);
  }
  HandEyeOptions options;
  options.setup = HandEyeSetup::kEyeToHand;
  const HandEyeResult result = calibrateHandEye(grid, intrinsics.camera, he, options);
  std::printf("cam0 eye-to-hand: RMS %.4f px, 3-sigma %.3f mm %.4f deg\n", result.rms_px,
              3e3 * result.X_sigma.tail<3>().norm(), 3 * result.X_sigma.head<3>().norm() / kDeg);
  expectPoseWithin(T_B_C, result.X, 1.0, 0.1);
  expectPoseWithin(T_E_T, result.Y, 1.0, 0.1);
}

}  // namespace
}  // namespace samfov
