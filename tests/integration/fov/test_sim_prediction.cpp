// Prediction against the simulator: the hierarchical controller turns the base to a yaw in
// samfov sim's closed loop (the default, realistic truth); the final simulated arm
// configuration is compared with the arm predictor's, and each feature's visibility in the
// render of the final simulated configuration with the optimizer's prediction.
#include <gtest/gtest.h>

#include <iostream>

#include "judge_util.hpp"
#include "samfov/core/yaml_util.hpp"
#include "samfov/fov/fov_optimizer.hpp"
#include "samfov/mission/closed_loop_runner.hpp"
#include "samfov/mission/scenario.hpp"
#include "samfov/sim/bullet_simulator.hpp"

namespace samfov::fov {
namespace {

/// The robot with its platform tilted by the suspension's roll and pitch about the suspension
/// point S (samfov/sim/bullet_simulator.hpp: R_W_B = Rx(roll) Ry(pitch) Rz(yaw), S one cable
/// length above the yaw joint's origin).
RobotModel tiltedModel(double roll, double pitch) {
  RobotModel model = test::samModel();
  const double L = realisticSimParams().suspension.cable_length_m;
  Eigen::Isometry3d& T = model.bodies[0].T_parent_joint;
  const Eigen::Vector3d origin = T.translation();
  T = Eigen::Translation3d(origin + Eigen::Vector3d(0, 0, L)) *
      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) *
      Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::Translation3d(0, 0, -L) *
      Eigen::Isometry3d(T.linear());
  return model;
}

/// Visible in the render: in the image, and nothing nearer than the feature at its pixel.
bool visibleInRender(const RenderResult& r, const CameraModel& cam, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p_C = r.T_C_W * p_W;
  Eigen::Vector2d uv;
  if (!project(cam, p_C, &uv)) return false;
  const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
  if (u < 0 || v < 0 || u >= r.width || v >= r.height) return false;
  const float depth = r.depthAt(u, v);
  return depth <= 0.0f || depth > p_C.z() - 0.005;
}

struct PredictionFigures {
  double worst_joint_rad = 0.0;
  int agree = 0;
  int total = 0;
};

/// Turns the base to each yaw in samfov sim's loop (the truth selected by `sim_yaml`) and
/// compares the final simulated configuration and its render with the prediction at the final
/// simulated yaw.
PredictionFigures compareWithSimulator(const std::string& sim_yaml) {
  const RobotModel& model = test::samModel();
  const CameraModel cam = test::cam0();
  const Scene scene = test::defaultScene();
  const VectorN q0 = test::startQ();
  std::cout << "suspension tilt at the start and the end, per target:\n";
  ViewObjective objective(model, cam, test::defaultFovConfig());
  objective.setTargets(targetsFromScene(scene));
  PredictionFigures out;
  for (double yaw_deg : {-110.0, -90.0, -70.0, -50.0, -30.0, 20.0, 40.0, 60.0, 80.0, 100.0}) {
    const std::string text = "base_yaw_target_deg: " + std::to_string(yaw_deg) +
                             "\nduration_s: 7.0\nyaw_step_at_s: 0.5\n" + sim_yaml;
    const mission::Scenario scenario =
        mission::parseScenario(yaml::loadString(text, "fov_prediction_" + std::to_string(yaw_deg)));
    VectorN q_final = q0;
    double roll0 = 0.0, pitch0 = 0.0, roll = 0.0, pitch = 0.0;
    bool first = true;
    mission::RunOptions options;
    options.on_step = [&](const mission::StepSample& s) {
      q_final = s.q;
      roll = s.platform_roll;
      pitch = s.platform_pitch;
      if (first) roll0 = roll, pitch0 = pitch, first = false;
    };
    mission::runScenario(scenario, options);
    // The prediction plans with the tilt the IMU reports at the start; the truth's render uses
    // the final true tilt.
    const RobotModel believed = tiltedModel(roll0, pitch0);
    ArmPredictor predictor(believed);
    predictor.reset(q0);
    const ArmPrediction p = predictor.predict(q_final[0]);
    EXPECT_TRUE(p.ok()) << yaw_deg;
    const double joint = (q_final.tail<7>() - p.q.tail<7>()).cwiseAbs().maxCoeff();
    out.worst_joint_rad = std::max(out.worst_joint_rad, joint);
    ViewObjective believed_view(believed, cam, test::defaultFovConfig());
    believed_view.setTargets(targetsFromScene(scene));
    ViewEvaluation predicted;
    believed_view.evaluate(p.q, q0[0], &predicted);
    const RobotModel truth = tiltedModel(roll, pitch);
    const test::DetectedView rendered = test::detectInRender(scene, q_final, truth);
    int agree = 0;
    for (size_t i = 0; i < objective.features().size(); ++i) {
      agree += visibleInRender(rendered.render, cam, objective.features()[i].p_W) ==
               predicted.features[i].visible;
    }
    out.agree += agree;
    out.total += static_cast<int>(objective.features().size());
    std::cout << "  [" << sim_yaml.substr(0, sim_yaml.size() - 1) << "] yaw " << yaw_deg
              << " deg: final " << q_final[0] * 180 / M_PI << ", worst arm joint vs prediction "
              << joint * 180 / M_PI << " deg, visibility agrees on " << agree << "/"
              << objective.features().size() << " (tilt " << roll0 * 180 / M_PI << ", "
              << pitch0 * 180 / M_PI << " -> " << roll * 180 / M_PI << ", " << pitch * 180 / M_PI
              << " deg)\n";
    if (std::getenv("FOV_DEBUG"))
      std::cout << "    sim  " << (q_final * 180 / M_PI).transpose() << "\n    pred "
                << (p.q * 180 / M_PI).transpose() << "\n";
  }
  std::cout << "worst joint difference " << out.worst_joint_rad * 180 / M_PI
            << " deg; visibility agreement " << out.agree << "/" << out.total << "\n";
  return out;
}

// The idealised loop (no latency, friction or swing): what the hierarchy itself does.
TEST(FovSimPrediction, IdealLoopReachesThePredictedConfigurationAndView) {
  const PredictionFigures f = compareWithSimulator("sim: {ideal: true}\n");
  // Measured: 0.027 deg worst joint, 365/370 features agree (the rest graze a link).
  EXPECT_LT(f.worst_joint_rad, test::deg(0.1));
  EXPECT_GE(f.agree, static_cast<int>(std::ceil(0.95 * f.total)));
}

// The realistic truth (1 period of delay, joint friction, the swinging platform, noise). The
// controller holds the tool in W on a platform that tilts by up to 1.2 deg as the arm's COM goes
// round; with the peg vertical, A1 and A6 are nearly parallel, so that tilt turns both by
// several degrees (the prediction plans with the tilt at the start). The silhouette barely
// changes: visibility still agrees.
TEST(FovSimPrediction, RealisticLoopStaysCloseToThePrediction) {
  const PredictionFigures f = compareWithSimulator("description: realistic\n");
  // Measured: 8.7 deg worst joint (A1 with A6), 358/370 features agree (96.8 %).
  EXPECT_LT(f.worst_joint_rad, test::deg(15.0));
  EXPECT_GE(f.agree, static_cast<int>(std::ceil(0.95 * f.total)));
}

}  // namespace
}  // namespace samfov::fov
