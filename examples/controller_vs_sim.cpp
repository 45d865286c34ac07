// Example: the hierarchical whole-body controller against the Bullet simulator. The tool tip is
// held where it is (task 1) while the base turns by 30 deg (task 2): the arm's null-space motion
// keeps the tool still as the platform turns under it. Prints how far the tool tip strayed and
// where the yaw ended.
//
// Run (from a build tree or an install):
//   build/examples/controller_vs_sim            # turn the base by 30 deg
//   build/examples/controller_vs_sim -20        # by -20 deg
// Output: examples/README.md. The full loop with logs, noise and the realistic truth is
// `samfov sim datasets/scenarios/fig3_torque.yaml` (src/samfov/mission/closed_loop_runner.cpp).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "samfov/control/controller_gains_io.hpp"
#include "samfov/control/hierarchical_controller.hpp"
#include "samfov/control/setpoint_shaper.hpp"
#include "samfov/control/task_references.hpp"
#include "samfov/core/error.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/sim/bullet_simulator.hpp"

int main(int argc, char** argv) {
  constexpr double kDegToRad = M_PI / 180.0;
  const double yaw_turn_deg = argc > 1 ? std::atof(argv[1]) : 30.0;
  try {
    const samfov::RobotModel model = samfov::loadUrdf(samfov::defaultUrdfPath());
    samfov::ControllerGains gains =
        samfov::loadControllerGains(samfov::defaultControllerGainsPath());

    // The truth. SimParams{} is the idealised loop (no latency, friction, noise or suspension);
    // samfov::realisticSimParams() is what `samfov sim` scenarios run on.
    samfov::SimParams params;
    params.base_mode = samfov::BaseMode::kTorque;  // tau[0] is a yaw torque
    samfov::BulletSimulator sim(model, params);
    samfov::VectorN q0;
    q0 << 0, 0, -16.2, 0, 68.3, 0, 84.5, 0;  // bent arm: the straight one is singular
    q0 *= kDegToRad;
    sim.reset(q0);
    // The momentum observer pairs each momentum change with the torque that caused it: tell it
    // the loop's latency (none here).
    gains.observer.delay_periods = params.command_latency_periods;

    // The loop talks to the robot only through RobotInterface (read, write, advance), as it
    // would to the hardware driver.
    samfov::RobotInterface& robot = sim;
    const double dt = robot.period();
    samfov::HierarchicalController controller(model, gains, robot.baseMode(), dt);
    controller.reset(robot.read());

    // References: hold the tool tip's current pose; the yaw set-point goes through the
    // minimum-jerk shaper, so the step reaches the controller as a smooth trajectory.
    samfov::RobotData data;
    samfov::TaskReferences references = samfov::holdCurrentReferences(model, data, q0);
    samfov::YawReferenceGenerator yaw_reference(model, gains.shaper);
    yaw_reference.reset(q0);
    const double yaw_target = yaw_reference.setTarget(q0[0] + yaw_turn_deg * kDegToRad, q0);

    samfov::RobotCommand command;
    double max_deviation_m = 0.0;
    int not_ok_steps = 0;
    const int steps = static_cast<int>(std::lround(4.0 / dt));  // 4 s at 1 kHz
    for (int k = 0; k < steps; ++k) {
      const samfov::RobotState state = robot.read();
      const samfov::ShapedReference yaw = yaw_reference.advance(dt);
      references.yaw_d = yaw.position;
      references.yaw_rate_d = yaw.rate;
      references.yaw_accel_d = yaw.accel;
      // step() is real-time: no allocation, no exceptions; it reports what it did.
      if (controller.step(state, references, command) != samfov::ControlStatus::kOk) {
        ++not_ok_steps;
      }
      robot.write(command);
      robot.advance();

      // The simulator's truth, for the printout only (the controller never sees it).
      samfov::forwardKinematics(model, data, sim.trueQ());
      const Eigen::Vector3d p_W_tool = samfov::framePose(model, data, model.ee_frame).translation();
      max_deviation_m =
          std::max(max_deviation_m, (p_W_tool - references.T_W_Ed.translation()).norm());
    }

    std::cout << "base yaw: target " << yaw_target / kDegToRad << " deg, final "
              << sim.trueQ()[0] / kDegToRad << " deg after " << steps * dt << " s\n";
    std::cout << "A1 turned by " << (sim.trueQ()[1] - q0[1]) / kDegToRad
              << " deg: the arm's null-space motion under the turning platform\n";
    std::cout << "tool-tip deviation: max " << max_deviation_m * 1e3 << " mm\n";
    std::cout << "controller steps not ok: " << not_ok_steps << " of " << steps << "\n";
  } catch (const samfov::Error& e) {
    std::cerr << "controller_vs_sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
