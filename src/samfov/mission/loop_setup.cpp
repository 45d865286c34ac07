#include "samfov/mission/loop_setup.hpp"
#include "samfov/core/input_file.hpp"

#include <filesystem>

#include "samfov/control/controller_gains_io.hpp"
#include "samfov/core/error.hpp"
#include "samfov/model/platform_tilt.hpp"

namespace samfov::mission {

ControllerAdapter::ControllerAdapter(ControllerKind kind, const RobotModel& model,
                                     const ControllerGains& gains, BaseMode mode, double period)
    : monitor_(model, period) {
  if (kind == ControllerKind::kHierarchical) {
    hierarchical_.emplace(model, gains, mode, period);
  } else {
    naive_.emplace(model, gains, mode, period);
  }
}

void ControllerAdapter::reset(const RobotState& state) {
  hierarchical_ ? hierarchical_->reset(state) : naive_->reset(state);
  monitor_.reset();
}

ControlStatus ControllerAdapter::step(const RobotState& measured, const TaskReferences& references,
                                      RobotCommand& command) {
  RobotState state = measured;
  if (monitor_.filter(state) == SensorCheck::kFault) {
    return hierarchical_ ? hierarchical_->safeStop(state, command)
                         : naive_->safeStop(state, command);
  }
  return hierarchical_ ? hierarchical_->step(state, references, command)
                       : naive_->step(state, references, command);
}

std::string faultSummary(const FaultInjector& faults, const ControllerAdapter& controller) {
  const JointStateMonitor& m = controller.monitor();
  std::string text = "faults acted in " + std::to_string(faults.faultyPeriods()) +
                     " control periods; the joint-state monitor rejected " +
                     std::to_string(m.spikesRejected()) + " spike readings";
  if (m.faultLatched()) {
    text += " and latched a sensor fault on joint " + std::to_string(m.faultJoint()) +
            " (safe command from then on)";
  }
  return text;
}

double ControllerAdapter::lambdaRatio() const {
  return hierarchical_ ? hierarchical_->lambdaOffDiagonalRatio() : 0.0;
}

void checkInitialState(const Scenario& scenario, const RobotModel& model,
                       const std::string& where) {
  const int joint = firstJointOutsideLimits(model, scenario.initial_q);
  if (joint >= 0) {
    throw Error(where + ": initial_q_deg[" + std::to_string(joint) + "]",
                jointLimitMessage(model, scenario.initial_q, joint));
  }
}

ControllerGains scenarioGains(const Scenario& scenario, const std::string& gains_path,
                              std::vector<std::string>& notes) {
  ControllerGains gains;
  std::string path = gains_path;
  if (path.empty() && unreadableFileReason(defaultControllerGainsPath()).empty()) {
    path = defaultControllerGainsPath();
  }
  if (!path.empty()) {
    gains = loadControllerGains(path);
  } else {
    notes.push_back("no controller gains file found; using the built-in ControllerGains defaults");
  }
  if (scenario.gains) gains = readControllerGains(*scenario.gains, gains);
  // The scenario's admittance section (default: the paper's 7.2 and 64) always wins.
  gains.admittance.inertia = scenario.admittance.inertia;
  gains.admittance.damping = scenario.admittance.damping;
  return gains;
}

SimParams simParams(const Scenario& scenario) {
  SimParams params = scenario.truth;
  params.base_mode = scenario.mode;
  // A programmatic Scenario that sets a std without `specified` still means it.
  if (scenario.noise.specified || scenario.noise.q_std_rad > 0.0 ||
      scenario.noise.qd_std_rad_s > 0.0) {
    params.q_noise_std_rad = scenario.noise.q_std_rad;
    params.qd_noise_std_rad_s = scenario.noise.qd_std_rad_s;
  }
  params.noise_seed = scenario.noise.seed;
  applyModelErrorFriction(scenario.model_error, params);
  if (scenario.sim.substeps) params.substeps = *scenario.sim.substeps;
  if (scenario.sim.base_rate_gain_Nms) params.base_rate_gain_Nms = *scenario.sim.base_rate_gain_Nms;
  if (scenario.sim.base_torque_limit_Nm) {
    params.base_torque_limit_Nm = *scenario.sim.base_torque_limit_Nm;
  }
  if (scenario.sim.link_damping) {
    params.linear_damping = *scenario.sim.link_damping;
    params.angular_damping = *scenario.sim.link_damping;
  }
  return params;
}

void matchGainsToTruth(const Scenario& scenario, const BulletSimulator& sim,
                       ControllerGains& gains) {
  const SimParams& p = sim.params();
  if (p.suspension.enabled) gains.platform.p_W_S = sim.suspensionPoint();
  // The loop's latency is a known property of the robot's interface (FRI): the observer pairs
  // each momentum change with the torque that caused it, unless the scenario's gains say.
  if (!(scenario.gains && scenario.gains->has("observer") &&
        (*scenario.gains)["observer"].has("delay_periods"))) {
    gains.observer.delay_periods = p.command_latency_periods + p.measurement_latency_periods;
  }
}

Eigen::Isometry3d tiltTransform(double roll, double pitch, const Eigen::Vector3d& p_W_S) {
  return platformTiltTransform(roll, pitch, p_W_S);
}

}  // namespace samfov::mission
