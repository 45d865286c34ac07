// The view objective and the solver on cases with a known answer, determinism, statuses, the
// config file's errors, and the 10 Hz hand-off without dither.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <random>

#include "fov_test_util.hpp"
#include "samfov/core/error.hpp"
#include "samfov/fov/fov_optimizer.hpp"
#include "samfov/fov/segment_distance.hpp"
#include "samfov/fov/yaw_planner.hpp"

namespace samfov::fov {
namespace {

FovConfig onlyWeights(FovWeights w) {
  FovConfig c = test::defaultFovConfig();
  c.weights = w;
  return c;
}

// A pinhole camera on the yaw axis looking straight down; its image is turned by theta0 about
// the optical axis, so the yaw that maps W's x to image right and y to image up is -theta0.
CameraModel downwardCamera(double theta0) {
  CameraModel cam = makePinholeCamera(1280, 960, 70.0 * M_PI / 180.0);
  cam.name = "down";
  cam.mount_frame = "platform";
  const Eigen::Matrix3d R_down = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  cam.T_mount_C = Eigen::Isometry3d::Identity();
  cam.T_mount_C.linear() =
      Eigen::AngleAxisd(theta0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_down;
  cam.T_mount_C.translation() = Eigen::Vector3d(0.0, 0.0, -0.05);
  return cam;
}

TEST(FovOptimizer, DownwardCameraAlignsTheJoystickAxesWithTheImage) {
  FovWeights w{};
  w.hidden = w.clearance = w.in_frame = w.viewing_angle = w.image_size = w.joint_limits = 0.0;
  w.yaw_change = 0.0;
  w.joystick_orthogonal = 1.0;
  w.joystick_aligned = 1.0;
  w.joystick_handedness = 2.0;
  FovConfig config = onlyWeights(w);
  config.hysteresis = 0.0;  // the objective and the solver, not the hysteresis
  for (double theta0_deg : {40.0, -25.0, 5.0}) {
    FovOptimizer optimizer(test::samModel(), downwardCamera(test::deg(theta0_deg)), config);
    const FovResult r = optimizer.solve(test::startQ(), targetsFromScene(test::defaultScene()));
    ASSERT_EQ(r.status, FovStatus::kOk);
    EXPECT_NEAR(r.psi_star * 180.0 / M_PI, -theta0_deg, 0.05) << theta0_deg;
    EXPECT_TRUE(r.view_star.joystick.valid);
    EXPECT_FALSE(r.view_star.joystick.mirrored);
    EXPECT_NEAR(r.view_star.joystick.angle_deg, 90.0, 1e-6);
    // x -> right, y -> up
    EXPECT_GT(r.view_star.joystick.x_px_per_m.x(), 0.0);
    EXPECT_LT(r.view_star.joystick.y_px_per_m.y(), 0.0);
    EXPECT_NEAR(r.view_star.terms.joystick_aligned, 0.0, 1e-9);
  }
}

TEST(FovOptimizer, BaseFrameJoystickIsYawInvariantForAPlatformCamera) {
  // The platform's axes turn with cam0: the joystick terms cannot depend on the yaw (up to the
  // tool tip's image position, which the pinhole downward camera makes irrelevant).
  FovConfig c = test::defaultFovConfig();
  c.joystick_frame = JoystickFrame::kBase;
  FovOptimizer optimizer(test::samModel(), downwardCamera(test::deg(40)), c);
  const auto sweep =
      optimizer.sweep(test::startQ(), targetsFromScene(test::defaultScene()), test::deg(10));
  int feasible = 0;
  for (const SweepSample& s : sweep) {
    if (!s.feasible) continue;
    ++feasible;
    EXPECT_NEAR(s.terms.joystick_aligned, sweep[18].terms.joystick_aligned, 1e-9) << s.psi;
  }
  EXPECT_GT(feasible, 10);
}

// One capsule fixed in W halfway between cam0 and the hole: the hole is hidden around yaw 0,
// and the optimum (clearance and a small yaw-change cost only) is the smallest turn that gives
// the sight line clearance_safe_m: the yaw where the segment distance equals r + c_safe,
// found here by bisection on an independent dense-sampling distance.
TEST(FovOptimizer, OneCapsuleBetweenCameraAndFeatureHasAKnownAnswer) {
  RobotModel model = test::samModel();
  model.capsules.clear();
  Capsule c;
  c.link_name = "post";
  c.body = -1;
  const CameraModel cam = test::cam0();
  // cam0's centre at yaw 0 and the hole (on the yaw axis here) in W.
  const Eigen::Vector3d camera = Eigen::Vector3d(0.0, 0.0, 1.6) + cam.T_mount_C.translation();
  const Eigen::Vector3d hole(0.0, 0.0, 0.3);
  c.T_body_capsule = Eigen::Isometry3d(Eigen::Translation3d(0.5 * (camera + hole)));
  c.radius = 0.03;
  c.length = 0.1;
  model.capsules.push_back(c);
  FovWeights w{};
  w.hidden = 10.0;
  w.clearance = 2.0;
  w.in_frame = w.viewing_angle = w.image_size = w.joint_limits = 0.0;
  w.joystick_orthogonal = w.joystick_aligned = w.joystick_handedness = 0.0;
  w.yaw_change = 1e-4;
  FovConfig config = onlyWeights(w);
  config.hinge_smoothing = 1e-3;  // a sharp hinge: the optimum sits on the boundary
  ViewTargets targets;
  targets.T_W_H = Eigen::Isometry3d(Eigen::Translation3d(hole));
  targets.hole_diameter_m = 1e-6;  // the rim collapses onto the centre
  FovOptimizer optimizer(model, cam, config);
  const FovResult r = optimizer.solve(test::startQ(), targets);
  ASSERT_EQ(r.status, FovStatus::kOk);
  EXPECT_EQ(r.view_current.hidden_count, static_cast<int>(r.view_current.features.size()));
  EXPECT_EQ(r.view_current.features[0].occluded_by, "post");
  EXPECT_EQ(r.view_star.hidden_count, 0);

  auto sampledDistance = [&](double psi) {
    const Eigen::Vector3d cam_psi = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) * camera;
    const Eigen::Vector3d c0 = c.T_body_capsule * Eigen::Vector3d(0, 0, -0.05),
                          c1 = c.T_body_capsule * Eigen::Vector3d(0, 0, 0.05);
    double best = 1e9;
    for (int i = 0; i <= 2000; ++i) {
      const Eigen::Vector3d p = cam_psi + (hole - cam_psi) * (i / 2000.0);
      for (int j = 0; j <= 200; ++j)
        best = std::min(best, (p - (c0 + (c1 - c0) * (j / 200.0))).norm());
    }
    return best;
  };
  const double target = c.radius + config.clearance_safe_m;
  const double sign = r.psi_star > 0 ? 1.0 : -1.0;
  double lo = 0.0, hi = sign * test::deg(90);
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (sampledDistance(mid) < target ? lo : hi) = mid;
  }
  EXPECT_NEAR(r.psi_star, lo, test::deg(0.3))
      << "psi* " << r.psi_star * 180 / M_PI << " deg, expected " << lo * 180 / M_PI;
}

TEST(FovOptimizer, DefaultSceneTurnsToAViewWithTheHoleVisible) {
  FovOptimizer optimizer(test::samModel(), test::cam0(), test::defaultFovConfig());
  const ViewTargets targets = targetsFromScene(test::defaultScene());
  const FovResult r = optimizer.solve(test::startQ(), targets);
  ASSERT_EQ(r.status, FovStatus::kOk);
  int hole_hidden_now = 0, hole_hidden_star = 0, n_hole = 0;
  for (size_t i = 0; i < r.view_current.features.size(); ++i) {
    if (optimizer.objective().features()[i].tag_id >= 0) continue;
    ++n_hole;
    hole_hidden_now += !r.view_current.features[i].visible;
    hole_hidden_star += !r.view_star.features[i].visible;
  }
  EXPECT_EQ(n_hole, 17);
  EXPECT_GT(hole_hidden_now, 8) << "premise: the arm hides the hole at the start";
  EXPECT_EQ(hole_hidden_star, 0);
  EXPECT_GT(r.view_star.score, r.view_current.score);
  EXPECT_LT(r.solve_ms, 200.0);
  // Determinism: the same inputs give the same psi*, bit for bit.
  const FovResult again = optimizer.solve(test::startQ(), targets);
  EXPECT_EQ(again.psi_star, r.psi_star);
  EXPECT_EQ(again.view_star.score, r.view_star.score);
  FovOptimizer fresh(test::samModel(), test::cam0(), test::defaultFovConfig());
  EXPECT_EQ(fresh.solve(test::startQ(), targets).psi_star, r.psi_star);
}

TEST(FovOptimizer, StatusesForNoTargetAndForTargetsBehindTheCamera) {
  FovOptimizer optimizer(test::samModel(), test::cam0(), test::defaultFovConfig());
  const FovResult none = optimizer.solve(test::startQ(), ViewTargets{});
  EXPECT_EQ(none.status, FovStatus::kNoTarget);
  ViewTargets above;  // a hole 1 m above the platform: never in view, but no error
  above.T_W_H = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 2.6));
  const FovResult r = optimizer.solve(test::startQ(), above);
  EXPECT_TRUE(r.status == FovStatus::kOk || r.status == FovStatus::kAlreadyOptimal);
  EXPECT_EQ(r.view_star.visible_count, 0);
  EXPECT_TRUE(std::isfinite(r.view_star.score));
}

TEST(FovYawPlanner, SlowlyMovingTargetDoesNotMakeTheYawDither) {
  // The box estimate drifts 3 mm/s along y for 20 s with 1 mm of tracker jitter; the planner
  // re-plans at 10 Hz from the arm the controller would have (the predictor at the shaped
  // yaw). Count yaw-target changes.
  const RobotModel& model = test::samModel();
  auto changes = [&](double hysteresis) {
    FovConfig config = test::defaultFovConfig();
    config.hysteresis = hysteresis;
    FovYawPlanner planner(model, test::cam0(), config);
    ArmPredictor arm(model);
    VectorN q = test::startQ();
    arm.reset(q);
    planner.reset(q);
    Scene scene = test::defaultScene();
    const Eigen::Vector3d p0 = scene.T_W_O.translation();
    std::mt19937 rng(4);
    std::normal_distribution<double> jitter(0.0, 0.001);
    for (int step = 0; step <= 20000; ++step) {
      const double t = step * 1e-3;
      if (step % 100 == 0) {
        scene.T_W_O.translation() =
            p0 + Eigen::Vector3d(jitter(rng), 0.003 * t - 0.03 + jitter(rng), 0.0);
      }
      planner.update(t, q, targetsFromScene(scene));
      const ShapedReference ref = planner.advance(1e-3);
      if (step % 10 == 0) {
        const ArmPrediction p = arm.predictFrom(q, ref.position);
        if (p.ok()) q = p.q;
      }
    }
    return planner.targetChanges();
  };
  const int with = changes(test::defaultFovConfig().hysteresis);
  const int without = changes(0.0);
  std::cout << "yaw-target changes over 200 plans: " << with << " with hysteresis, " << without
            << " without\n";
  EXPECT_GE(with, 1);  // it does turn to the view
  // Measured 2 (the first turn to the view, then one as the view at the target degrades);
  // 12 without hysteresis.
  EXPECT_LE(with, 4) << "yaw-target changes with hysteresis over 200 plans";
  EXPECT_GT(without, with) << "without hysteresis the target moves with every plan";
}

TEST(FovConfig, FileErrorsNameTheFieldAndDefaultsMatchTheShippedFile) {
  const FovConfig shipped = test::defaultFovConfig();
  const FovConfig defaults;
  EXPECT_EQ(shipped.weights.hidden, defaults.weights.hidden);
  EXPECT_EQ(shipped.weights.yaw_change, defaults.weights.yaw_change);
  EXPECT_EQ(shipped.grid_samples, defaults.grid_samples);
  EXPECT_NEAR(shipped.joint_margin_safe_rad, defaults.joint_margin_safe_rad, 1e-12);
  EXPECT_NEAR(shipped.joint_limit_margin_rad, defaults.joint_limit_margin_rad, 1e-4);
  EXPECT_NEAR(shipped.predictor_step_rad, defaults.predictor_step_rad, 1e-12);
  const std::string dir = ::testing::TempDir();
  auto expectError = [&](const std::string& text, const std::string& needle) {
    const std::string path =
        dir + "/fov_config_" + std::to_string(std::hash<std::string>{}(text)) + ".yaml";
    std::ofstream(path) << text;
    try {
      loadFovConfig(path);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expectError("weights: {hiden: 1}\n", "hiden");
  expectError("weights: {hidden: -1}\n", "weights.hidden");
  expectError("weights: {hidden: .nan}\n", "weights.hidden");
  expectError("solver: {grid_samples: 2}\n", "grid_samples");
  expectError("joystick: {frame: sideways}\n", "joystick.frame");
  expectError("predictor: {base_mode: torque}\n", "base_mode");
  expectError("predictor: {step_deg: 0}\n", "step_deg");
  expectError("[1, 2]\n", "map");
  expectError("weights: {hidden: [1\n", "");
  EXPECT_THROW(loadFovConfig(dir + "/does_not_exist.yaml"), Error);
}

}  // namespace
}  // namespace samfov::fov
