// Real-time factor of pure physics stepping: the 8-DoF SAM multibody swinging freely under
// gravity with zero torque, 10 s of simulated time per iteration (10000 periods of 1 ms).

#include <benchmark/benchmark.h>

#include <string>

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

BENCHMARK_MAIN();
