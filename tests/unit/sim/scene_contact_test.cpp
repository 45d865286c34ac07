// Static scene colliders: the box top stops the peg, the hole lets it in, the floor holds the
// links; and self-collision with its parent/child filter adds no phantom contacts.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "samfov/model/dynamics.hpp"
#include "samfov/model/inverse_kinematics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/sim/bullet_simulator.hpp"
#include "sim_test_util.hpp"

namespace samfov {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

VectorN startPose() {  // datasets/scenarios default: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0] deg
  VectorN q;
  q << 0.0, 0.0, -16.2, 0.0, 68.3, 0.0, 84.5, 0.0;
  return q * kDeg;
}

// The default scene: from the default start the peg, held vertical, reaches the hole's bottom.
const Scene& scene() {
  static const Scene s = loadScene(std::string(SAMFOV_SOURCE_DIR) + "/models/scene.yaml");
  return s;
}

// The library's inverse kinematics on the tool tip's pose, base yaw locked.
VectorN solveIk(const RobotModel& model, const VectorN& q, const Eigen::Isometry3d& T_W_target) {
  RobotData data;
  IkOptions options;
  options.locked[0] = true;
  const IkResult r = solveFramePoseIk(model, data, model.ee_frame, T_W_target, q, options);
  EXPECT_EQ(r.status, IkStatus::kConverged) << "IK left " << r.position_error_m << " m";
  return r.q;
}

double tipZ(const RobotModel& model, const BulletSimulator& sim) {
  const Frame& tip = model.frames[model.ee_frame];
  return (sim.trueBodyPose(tip.body) * tip.T_body_frame).translation().z();
}

struct Descent {
  double min_tip_z = 1e9;
  double final_tip_z = 0.0;
  int max_contacts = 0;
};

// Moves the tool tip along the straight line of `path` (IK waypoints, joint-space linear between
// them) on a smooth ramp (1.5 s) with a computed-torque PD on the truth (omega_n = 10 rad/s),
// then holds for 1 s. (One joint-space segment bows the tip 9 mm off the hole's axis over 14 cm;
// the flat peg then lands on the rim.)
Descent descend(const std::vector<VectorN>& path) {
  const RobotModel& model = simtest::samModel();
  BulletSimulator sim(model, SimParams());
  sim.addStaticScene(scene());
  sim.reset(path.front());
  RobotData data;
  Descent out;
  const int segments = static_cast<int>(path.size()) - 1;
  for (int k = 0; k < 2500; ++k) {
    const double s = std::min(1.0, sim.time() / 1.5);
    const double u = s * s * (3.0 - 2.0 * s) * segments;
    const int i = std::min(segments - 1, static_cast<int>(u));
    const VectorN q_ref =
        path[static_cast<std::size_t>(i)] +
        (u - i) * (path[static_cast<std::size_t>(i + 1)] - path[static_cast<std::size_t>(i)]);
    const RobotState state = sim.read();
    computeAllTerms(model, data, state.q, state.qd);
    RobotCommand command;
    command.tau =
        data.M * (100.0 * (q_ref - state.q) - 20.0 * state.qd) + data.C * state.qd + data.g;
    sim.write(command);
    sim.advance();
    EXPECT_TRUE(sim.healthy());
    out.min_tip_z = std::min(out.min_tip_z, tipZ(model, sim));
    out.max_contacts = std::max(out.max_contacts, sim.contactCount());
  }
  out.final_tip_z = tipZ(model, sim);
  return out;
}

Eigen::Isometry3d toolPoseAt(const VectorN& q) {
  const RobotModel& model = simtest::samModel();
  RobotData data;
  forwardKinematics(model, data, q);
  return framePose(model, data, model.ee_frame);
}

// A vertical peg (tool z pointing down) with its tip at p_W.
Eigen::Isometry3d verticalToolAt(const Eigen::Vector3d& p_W) {
  Eigen::Isometry3d T = toolPoseAt(startPose());
  const Eigen::Vector3d z = T.linear().col(2);
  const Eigen::Quaterniond tilt = Eigen::Quaterniond::FromTwoVectors(z, -Eigen::Vector3d::UnitZ());
  T.linear() = tilt.toRotationMatrix() * T.linear();
  T.translation() = p_W;
  return T;
}

// IK waypoints every 1 cm on the straight line from the vertical tool at p_from to p_to.
std::vector<VectorN> straightPath(const Eigen::Vector3d& p_from, const Eigen::Vector3d& p_to) {
  const RobotModel& model = simtest::samModel();
  const int n = std::max(1, static_cast<int>(std::ceil((p_to - p_from).norm() / 0.01)));
  std::vector<VectorN> path{solveIk(model, startPose(), verticalToolAt(p_from))};
  for (int i = 1; i <= n; ++i) {
    path.push_back(solveIk(model, path.back(), verticalToolAt(p_from + (p_to - p_from) * i / n)));
  }
  return path;
}

TEST(SimScene, BoxTopStopsThePeg) {
  const Eigen::Vector3d top = scene().T_W_O.translation();
  // Beside the hole, 10 cm along the box's -x axis (towards the arm): aim 4 cm into the box.
  const Eigen::Vector3d p = scene().T_W_H().translation() - scene().T_W_O.linear().col(0) * 0.1;
  const std::vector<VectorN> path =
      straightPath(p + Eigen::Vector3d(0, 0, 0.05), p - Eigen::Vector3d(0, 0, 0.04));
  ASSERT_NEAR(toolPoseAt(path.back()).translation().z(), top.z() - 0.04, 1e-6);
  const Descent d = descend(path);
  std::cout << "[sim] peg on the box top: min tip z - top = " << (d.min_tip_z - top.z()) * 1e3
            << " mm, contacts " << d.max_contacts << "\n";
  EXPECT_GT(d.max_contacts, 0);
  EXPECT_GT(d.min_tip_z, top.z() - 0.003);  // at most 3 mm penetration
}

TEST(SimScene, HoleAdmitsThePeg) {
  const Eigen::Vector3d mouth = scene().T_W_H().translation();
  const Descent d = descend(
      straightPath(mouth + Eigen::Vector3d(0, 0, 0.05), mouth - Eigen::Vector3d(0, 0, 0.04)));
  std::cout << "[sim] peg into the hole: final tip z - mouth = "
            << (d.final_tip_z - mouth.z()) * 1e3 << " mm (target -40 mm)\n";
  EXPECT_NEAR(d.final_tip_z, mouth.z() - 0.04, 0.003);
}

TEST(SimScene, PegStopsAtTheHoleBottom) {
  const Eigen::Vector3d mouth = scene().T_W_H().translation();
  const Descent d = descend(
      straightPath(mouth + Eigen::Vector3d(0, 0, 0.05), mouth - Eigen::Vector3d(0, 0, 0.09)));
  std::cout << "[sim] peg at the hole bottom: min tip z - mouth = "
            << (d.min_tip_z - mouth.z()) * 1e3 << " mm (bottom at " << -scene().hole_depth_m * 1e3
            << " mm)\n";
  EXPECT_GT(d.min_tip_z, mouth.z() - scene().hole_depth_m - 0.003);
  EXPECT_LT(d.final_tip_z, mouth.z() - scene().hole_depth_m + 0.003);
}

// The capsules of parent and child overlap at every joint; the filter must exclude them, so a
// still arm in zero gravity stays still with self-collision on.
TEST(SimScene, SelfCollisionFilterAddsNoPhantomContacts) {
  RobotModel model = simtest::samModel();
  model.gravity_W.setZero();
  SimParams params;
  params.self_collision = true;
  BulletSimulator sim(model, params);
  sim.reset(startPose());
  for (int k = 0; k < 500; ++k) sim.advance();
  EXPECT_EQ(sim.contactCount(), 0);
  EXPECT_LT((sim.trueQ() - startPose()).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace samfov
