#pragma once
/// @file
/// What every closed loop of the mission module sets up the same way: the controller behind one
/// face (hierarchical or naive), the gains file plus a scenario's overrides, the truth's
/// SimParams from a scenario, the start-state check, and the suspended platform's tilt as a
/// rigid transform. Used by `samfov sim` (closed_loop_runner) and `samfov run` (mission_runner).

#include <optional>
#include <string>
#include <vector>

#include "samfov/control/controller_gains.hpp"
#include "samfov/control/hierarchical_controller.hpp"
#include "samfov/control/joint_state_monitor.hpp"
#include "samfov/control/naive_controller.hpp"
#include "samfov/mission/scenario.hpp"
#include "samfov/sim/bullet_simulator.hpp"
#include "samfov/sim/fault_injector.hpp"

namespace samfov::mission {

/// The two controllers behind one face.
/// The two controllers behind one face, with the joint-state monitor in front: a spike is
/// replaced by the prediction, and a latched sensor fault (frozen reading, persistent jump)
/// sends the safe command (kSafeSensorFault) until reset().
class ControllerAdapter {
 public:
  ControllerAdapter(ControllerKind kind, const RobotModel& model, const ControllerGains& gains,
                    BaseMode mode, double period);
  void reset(const RobotState& state);
  ControlStatus step(const RobotState& state, const TaskReferences& references,
                     RobotCommand& command);
  /// max |off-diagonal block of Lambda| / max |Lambda| of the last step; 0 for the naive one.
  double lambdaRatio() const;
  bool hasLambda() const { return hierarchical_.has_value(); }
  const JointStateMonitor& monitor() const { return monitor_; }

 private:
  std::optional<HierarchicalController> hierarchical_;
  std::optional<NaiveController> naive_;
  JointStateMonitor monitor_;
};

/// One line for a run's notes: the faults injected and how the monitor answered them.
std::string faultSummary(const FaultInjector& faults, const ControllerAdapter& controller);

/// Throws samfov::Error (naming `where` and the joint) when initial_q is outside the limits.
void checkInitialState(const Scenario& scenario, const RobotModel& model, const std::string& where);

/// The gains file (`gains_path`, or models/controller/default_gains.yaml) with the scenario's
/// `gains:` and `admittance:` on top. A missing default file is noted in `notes`.
ControllerGains scenarioGains(const Scenario& scenario, const std::string& gains_path,
                              std::vector<std::string>& notes);

/// The truth: scenario.truth with the base mode, noise, model-error friction and overrides.
SimParams simParams(const Scenario& scenario);

/// What the controller knows of the truth's interface: the suspension point (the cable length is
/// measured) and, unless the scenario's gains set it, the loop latency for the observer.
void matchGainsToTruth(const Scenario& scenario, const BulletSimulator& sim,
                       ControllerGains& gains);

/// The suspended platform's tilt as the rigid motion about the suspension point p_W_S:
/// T = [R_x(roll) R_y(pitch), p_S - R p_S] (identity for zero tilt).
Eigen::Isometry3d tiltTransform(double roll, double pitch, const Eigen::Vector3d& p_W_S);

}  // namespace samfov::mission
