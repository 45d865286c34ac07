// Real-time factor of pure physics stepping: the 8-DoF SAM multibody swinging freely under
// gravity with zero torque, 10 s of simulated time per iteration (10000 periods of 1 ms).
// And the cost of one control period (write + advance, 4 substeps) with the peg in contact:
// held still (gravity + J^T of a push at the tip + a joint PD about the pose), on the top face,
// on the bottom of the tight hole against its wall, and free above the hole for reference.

#include <benchmark/benchmark.h>

#include <string>

#include "samfov/model/dynamics.hpp"
#include "samfov/model/inverse_kinematics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/sim/bullet_simulator.hpp"

namespace {

const samfov::RobotModel& samModel() {
  static const samfov::RobotModel model =
      samfov::loadUrdf(std::string(SAMFOV_SOURCE_DIR) + "/models/sam.urdf");
  return model;
}

void BM_SimTenSeconds(benchmark::State& state, samfov::BaseMode mode, bool with_scene,
                      bool joint_limits = true, bool realistic = false) {
  samfov::SimParams params = realistic ? samfov::realisticSimParams() : samfov::SimParams();
  params.joint_position_limits = joint_limits;
  params.substeps = static_cast<int>(state.range(0));
  params.base_mode = mode;
  samfov::BulletSimulator sim(samModel(), params);
  // The default scene's floor and box: the swinging peg and wrist hit the box top.
  if (with_scene) sim.addStaticScene(samfov::loadScene(samfov::defaultScenePath()));
  samfov::VectorN q0;
  q0 << 0.0, 0.2, 0.3, 0.2, -0.3, 0.2, 0.3, 0.1;
  const double simulated_s = 10.0;
  const int periods = static_cast<int>(simulated_s / params.dt_s);
  samfov::RobotCommand command;
  command.base_yaw_rate_ref = 0.1;
  for (auto _ : state) {
    sim.reset(q0);
    for (int k = 0; k < periods; ++k) {
      sim.write(command);
      sim.advance();
    }
    benchmark::DoNotOptimize(sim.trueQ());
  }
  // Simulated seconds per wall-clock second.
  state.counters["rt_factor"] = benchmark::Counter(
      simulated_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

enum class PegPlace { kAboveHole, kOnTopFace, kInTightHole };

// The peg vertical with its tip at `place`, pushed down by 10 N (and 5 N against the wall in the
// hole); one control period per iteration.
void BM_SimPeriodPegContact(benchmark::State& state, PegPlace place, bool with_scene) {
  const samfov::RobotModel& model = samModel();
  const samfov::Scene scene =
      samfov::loadScene(std::string(SAMFOV_SOURCE_DIR) + "/models/scene_tight.yaml");
  samfov::VectorN q_start;
  q_start << 0.0, 0.0, -16.2, 0.0, 68.3, 0.0, 84.5, 0.0;
  q_start *= 3.14159265358979323846 / 180.0;
  samfov::RobotData data;
  samfov::forwardKinematics(model, data, q_start);
  Eigen::Isometry3d T = samfov::framePose(model, data, model.ee_frame);
  T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(T.linear().col(2)),
                                                  -Eigen::Vector3d::UnitZ())
                   .toRotationMatrix() *
               T.linear();
  Eigen::Vector3d push_W(0.0, 0.0, -10.0);
  Eigen::Vector3d tip_H(0.0, 0.0, 0.03);
  if (place == PegPlace::kOnTopFace) tip_H = Eigen::Vector3d(-0.1, 0.0, 0.0);
  if (place == PegPlace::kInTightHole) {
    tip_H = Eigen::Vector3d(0.001, 0.0, -scene.hole_depth_m);
    push_W.x() = 5.0;
  }
  T.translation() = scene.T_W_H() * tip_H;
  samfov::IkOptions options;
  options.locked[0] = true;
  const samfov::IkResult ik =
      samfov::solveFramePoseIk(model, data, model.ee_frame, T, q_start, options);
  samfov::computeGravity(model, data, ik.q);
  samfov::RobotCommand command;
  command.tau = data.g;
  if (place != PegPlace::kAboveHole) {
    samfov::Matrix6N J;
    samfov::frameBodyJacobian(model, data, model.ee_frame, J);
    samfov::Vector6 wrench = samfov::Vector6::Zero();
    wrench.head<3>() = T.linear().transpose() * push_W;
    command.tau += J.transpose() * wrench;
  }
  samfov::BulletSimulator sim(model, samfov::SimParams());
  if (with_scene) sim.addStaticScene(scene);
  sim.reset(ik.q);
  // A joint PD about the pose holds the arm (the constant push alone lets it drift); its cost is
  // a few vector operations.
  const samfov::VectorN q_hold = ik.q;
  const auto hold = [&](const samfov::BulletSimulator& s) {
    samfov::RobotCommand c = command;
    c.tau += 200.0 * (q_hold - s.trueQ()) - 5.0 * s.trueQd();
    return c;
  };
  for (int k = 0; k < 500; ++k) {  // settle into contact
    sim.write(hold(sim));
    sim.advance();
  }
  const int peg = model.frames[static_cast<std::size_t>(model.ee_frame)].body;
  for (auto _ : state) {
    sim.write(hold(sim));
    sim.advance();
  }
  const samfov::ContactWrench w = sim.contactWrenchOnBody(peg);
  state.counters["contact_N"] = w.force_W.norm();
  state.counters["points"] = w.points;
}
}  // namespace

BENCHMARK_CAPTURE(BM_SimTenSeconds, torque, samfov::BaseMode::kTorque, false)
    ->Arg(1)
    ->Arg(4)
    ->Arg(8)
    ->Unit(benchmark::kMillisecond);
// The cost of the joint-limit constraints (8 unilateral rows per substep).
BENCHMARK_CAPTURE(BM_SimTenSeconds, torque_no_joint_limits, samfov::BaseMode::kTorque, false, false)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimTenSeconds, velocity, samfov::BaseMode::kVelocity, false)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimTenSeconds, torque_scene, samfov::BaseMode::kTorque, true)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond);

// The realistic truth (latency, friction motors, quantisation, the suspension's two extra links).
BENCHMARK_CAPTURE(BM_SimTenSeconds, torque_realistic, samfov::BaseMode::kTorque, false, true, true)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond);

// One control period (1 ms, 4 substeps) with the peg in contact; the mission runs 60 s of them.
BENCHMARK_CAPTURE(BM_SimPeriodPegContact, free_no_scene, PegPlace::kAboveHole, false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SimPeriodPegContact, above_hole, PegPlace::kAboveHole, true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SimPeriodPegContact, on_top_face, PegPlace::kOnTopFace, true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SimPeriodPegContact, in_tight_hole, PegPlace::kInTightHole, true)
    ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
