// Hand-eye and eye-to-hand calibration on ViSP's Franka data against ViSP's published results.
#include <gtest/gtest.h>

#include <cstdio>

#include "samfov/calibration/hand_eye_calibration.hpp"
#include "visp_data.hpp"

namespace samfov {
namespace {

using test::kVispDir;

CameraModel vispCamera() {
  // franka_camera.xml (both folders): no distortion.
  CameraModel cam;
  cam.width = 640;
  cam.height = 480;
  cam.fx = 607.5931396484375;
  cam.fy = 607.574951171875;
  cam.cx = 323.46282958984375;
  cam.cy = 243.25529479980469;
  return cam;
}

std::vector<HandEyeView> loadViews(const std::string& folder, const CalibrationTarget& target) {
  TargetDetector detector(target);
  std::vector<HandEyeView> views;
  for (int i = 1; i <= 8; ++i) {
    HandEyeView v;
    v.name = folder + "/franka_image-" + std::to_string(i) + ".png";
    v.observation = detector.detect(loadGrayImage(v.name).view());
    v.T_B_H = test::readVispPose(folder + "/franka_pose_rPe_" + std::to_string(i) + ".yaml");
    views.push_back(v);
  }
  return views;
}

void printPose(const char* what, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d tu = thetaUFromRotation(T.linear()) * 180.0 / M_PI;
  std::printf("%s: t [%.6f %.6f %.6f] m, theta-u [%.4f %.4f %.4f] deg\n", what, T.translation().x(),
              T.translation().y(), T.translation().z(), tu.x(), tu.y(), tu.z());
}

double angleDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return rotationAngle(a.linear().transpose() * b.linear()) * 180.0 / M_PI;
}

TEST(HandEyeReal, VispEyeInHandMatchesPublishedEmc) {
  const CalibrationTarget board =
      parseCalibrationTarget("{type: chessboard, rows: 6, cols: 9, square_m: 0.0236}", "board");
  const std::vector<HandEyeView> views = loadViews(kVispDir + "/data-eye-in-hand", board);
  HandEyeOptions options;
  options.setup = HandEyeSetup::kEyeInHand;
  const HandEyeResult result = calibrateHandEye(board, vispCamera(), views, options);
  const Eigen::Isometry3d eMc_visp = test::vispPose(
      Eigen::Vector3d(0.0577152, -0.0339249, -0.0422769), Eigen::Vector3d(0.1022, 0.5256, 90.6295));
  printPose("samfov eMc", result.X);
  printPose("ViSP   eMc", eMc_visp);
  const double dt = (result.X.translation() - eMc_visp.translation()).norm();
  const double dr = angleDeg(result.X, eMc_visp);
  std::printf(
      "eye-in-hand: |dt| %.3f mm, dR %.4f deg, RMS %.4f px (closed form park %.4f px), "
      "3-sigma t [%.2f %.2f %.2f] mm, R [%.3f %.3f %.3f] deg, spread %.3f deg %.2f mm\n",
      dt * 1e3, dr, result.rms_px, result.closed_forms[0].rms_px, 3e3 * result.X_sigma[3],
      3e3 * result.X_sigma[4], 3e3 * result.X_sigma[5], 3 * result.X_sigma[0] * 180 / M_PI,
      3 * result.X_sigma[1] * 180 / M_PI, 3 * result.X_sigma[2] * 180 / M_PI,
      result.consistency.rotation_rms_deg, result.consistency.translation_rms_m * 1e3);
  for (const auto& v : result.views)
    std::printf("  %s: %s pnp %.3f px, closed form %.3f px, final %.3f px\n", v.name.c_str(),
                v.status.c_str(), v.pnp_rms_px, v.closed_form_rms_px, v.rms_px);
  for (const auto& cf : result.closed_forms) {
    std::printf("  %s: ok %d rms %.3f refined %.3f\n", handEyeMethodName(cf.method).c_str(), cf.ok,
                cf.rms_px, cf.refined_rms_px);
    printPose("    X", cf.X);
  }
  EXPECT_EQ(result.used_views, 8);
  EXPECT_LT(dt, 0.002);
  EXPECT_LT(dr, 0.2);
  EXPECT_TRUE(result.refined);
  EXPECT_GE(result.distinct_rotation_axes, 2);
}

CalibrationTarget eyeToHandTag() {
  // One tag36h11 of 0.048 m (apriltag-data.txt), id 10, on the end effector.
  return parseCalibrationTarget(
      "{type: aprilgrid, rows: 1, cols: 1, tag_size_m: 0.048, spacing_ratio: 0.0, first_id: 10}",
      "tag");
}

const ClosedFormResult& closedFormOf(const HandEyeResult& r, HandEyeMethod m) {
  for (const ClosedFormResult& cf : r.closed_forms)
    if (cf.method == m) return cf;
  throw std::runtime_error("method missing");
}

TEST(HandEyeReal, VispEyeToHandRefinedBeatsParkAndBracketsIt) {
  const CalibrationTarget tag = eyeToHandTag();
  const std::vector<HandEyeView> views = loadViews(kVispDir + "/data-eye-to-hand", tag);
  HandEyeOptions options;
  options.setup = HandEyeSetup::kEyeToHand;
  const HandEyeResult result = calibrateHandEye(tag, vispCamera(), views, options);
  ASSERT_EQ(result.used_views, 8);
  const ClosedFormResult& park = closedFormOf(result, HandEyeMethod::kPark);
  ASSERT_TRUE(park.ok);
  const Eigen::Isometry3d rMc_visp = test::vispPose(Eigen::Vector3d(0.954036, -0.0512357, 0.476220),
                                                    Eigen::Vector3d(-63.2607, -63.7556, 73.8853));
  printPose("samfov rMc", result.X);
  printPose("PARK   rMc", park.X);
  printPose("ViSP   rMc", rMc_visp);
  std::printf(
      "eye-to-hand: RMS %.4f px vs PARK %.4f px; to ViSP |dt| %.2f mm dR %.3f deg; to PARK "
      "|dt| %.2f mm dR %.3f deg; 3-sigma t [%.2f %.2f %.2f] mm R [%.3f %.3f %.3f] deg; "
      "spread %.3f deg %.2f mm\n",
      result.rms_px, park.rms_px, 1e3 * (result.X.translation() - rMc_visp.translation()).norm(),
      angleDeg(result.X, rMc_visp), 1e3 * (result.X.translation() - park.X.translation()).norm(),
      angleDeg(result.X, park.X), 3e3 * result.X_sigma[3], 3e3 * result.X_sigma[4],
      3e3 * result.X_sigma[5], 3 * result.X_sigma[0] * 180 / M_PI,
      3 * result.X_sigma[1] * 180 / M_PI, 3 * result.X_sigma[2] * 180 / M_PI,
      result.consistency.rotation_rms_deg, result.consistency.translation_rms_m * 1e3);
  for (const ClosedFormResult& cf : result.closed_forms) {
    std::printf("  %-10s closed form RMS %8.3f px, to PARK %7.2f mm %6.2f deg\n",
                handEyeMethodName(cf.method).c_str(), cf.rms_px,
                1e3 * (cf.X.translation() - park.X.translation()).norm(), angleDeg(cf.X, park.X));
  }
  EXPECT_LT(result.rms_px, park.rms_px);
  const Vector6 d = poseDifference(park.X, result.X);
  for (int i = 0; i < 6; ++i) {
    EXPECT_GT(result.X_sigma[i], 0.0);
    EXPECT_LE(std::abs(d[i]), 3.0 * result.X_sigma[i]) << "component " << i;
  }
  // The published result used other intrinsics; it lands within about 1 cm / 1 deg.
  EXPECT_LT((result.X.translation() - rMc_visp.translation()).norm(), 0.02);
  EXPECT_LT(angleDeg(result.X, rMc_visp), 2.0);
}

// TSAI, HORAUD and DANIILIDIS give wrong closed forms on this set (100+ deg off). Whichever
// method is requested, the result must be the same: the refinement is started from every closed
// form and keeps the lowest cost. Started from TSAI's alone it also converges; from HORAUD's
// (179 deg off) or DANIILIDIS' (2 m off) alone it does not, which is why multi-start is the
// default.
TEST(HandEyeReal, VispEyeToHandRefinementDoesNotDependOnTheClosedForm) {
  const CalibrationTarget tag = eyeToHandTag();
  const std::vector<HandEyeView> views = loadViews(kVispDir + "/data-eye-to-hand", tag);
  HandEyeOptions options;
  options.setup = HandEyeSetup::kEyeToHand;
  const HandEyeResult reference = calibrateHandEye(tag, vispCamera(), views, options);
  for (HandEyeMethod m : {HandEyeMethod::kTsai, HandEyeMethod::kHoraud, HandEyeMethod::kDaniilidis,
                          HandEyeMethod::kAndreff, HandEyeMethod::kPark}) {
    SCOPED_TRACE(handEyeMethodName(m));
    options.method = m;
    const HandEyeResult r = calibrateHandEye(tag, vispCamera(), views, options);
    const double closed_dt = (r.closed_forms[0].X.translation() - reference.X.translation()).norm();
    const double dt = (r.X.translation() - reference.X.translation()).norm();
    std::printf(
        "  start %-10s closed form off by %7.2f mm %6.2f deg -> refined off by %.4f mm %.5f deg\n",
        handEyeMethodName(m).c_str(), 1e3 * closed_dt, angleDeg(r.closed_forms[0].X, reference.X),
        1e3 * dt, angleDeg(r.X, reference.X));
    EXPECT_LT(dt, 1e-4);
    EXPECT_LT(angleDeg(r.X, reference.X), 0.01);
    EXPECT_LT(r.rms_px, 0.9 * closedFormOf(r, HandEyeMethod::kPark).rms_px);
  }
  options.method = HandEyeMethod::kTsai;
  options.multi_start = false;
  const HandEyeResult tsai_only = calibrateHandEye(tag, vispCamera(), views, options);
  EXPECT_GT(angleDeg(tsai_only.closed_forms[0].X, reference.X), 90.0);
  EXPECT_LT((tsai_only.X.translation() - reference.X.translation()).norm(), 1e-4);
  EXPECT_LT(angleDeg(tsai_only.X, reference.X), 0.01);
}

}  // namespace
}  // namespace samfov
