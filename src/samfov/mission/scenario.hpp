#pragma once
/// @file
/// A closed-loop simulation scenario (`samfov sim SCENARIO.yaml`): base mode, controller, initial
/// state, references, gains override, model error and sensor noise. Every key has a documented
/// default (datasets/scenarios/README.md) and an unknown key is an error naming it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "samfov/control/robot_interface.hpp"
#include "samfov/core/types.hpp"
#include "samfov/core/yaml_util.hpp"
#include "samfov/model/model_error.hpp"
#include "samfov/sim/bullet_simulator.hpp"
#include "samfov/sim/fault_injector.hpp"

namespace samfov::mission {

enum class ControllerKind {
  kHierarchical,  // the paper's decoupling whole-body controller
  kNaive,         // EE impedance plus a joint-space yaw PD without null-space projection
};

/// Base admittance (paper eq. 21), used in BaseMode::kVelocity.
struct AdmittanceSpec {
  double inertia = 7.2;   // M_adm, kg m^2
  double damping = 64.0;  // D_adm, kg m^2 / s
};

/// White measurement noise on what the controller reads (the truth is logged).
struct NoiseSpec {
  double q_std_rad = 0.0;
  double qd_std_rad_s = 0.0;
  std::uint64_t seed = 1;
  /// The scenario has a `noise` key; otherwise the truth's own noise (SimParams) applies:
  /// realisticSimParams()' qd noise, or none with `sim: {ideal: true}`.
  bool specified = false;
};

/// Overrides of the simulator's defaults (samfov/sim/bullet_simulator.hpp, SimParams). The
/// other `sim:` keys (latency, friction, platform, IMU, ...) land in Scenario::truth.
struct SimOverrides {
  std::optional<int> substeps;
  std::optional<double> base_rate_gain_Nms;
  std::optional<double> base_torque_limit_Nm;
  std::optional<double> link_damping;  // Bullet's linear and angular link damping
  /// `sim: {ideal: true}`: the idealised loop of SimParams' defaults (no latency, friction,
  /// quantisation, suspension or noise), which reproduces the figures before issue 10.
  bool ideal = false;
};

/// `ee_target: {xyz: [m], rpy_deg: [deg], start_s: 0, duration_s: 2}` (world frame).
struct EeTargetSpec {
  Eigen::Isometry3d T_W_target = Eigen::Isometry3d::Identity();
  double start_s = 0.0;
  double duration_s = 2.0;
};

struct Scenario {
  std::string source_file;  // for messages; empty for inline text
  std::string description;
  /// Robot URDF (the truth and, perturbed, the controller's model), resolved against the
  /// scenario file's folder. Empty: models/sam.urdf.
  std::string urdf_path;
  BaseMode mode = BaseMode::kTorque;
  ControllerKind controller = ControllerKind::kHierarchical;
  double duration_s = 8.0;
  /// Bent default: the straight-hanging arm is singular for J_3^aug (docs/architecture.md,
  /// Safety).
  VectorN initial_q = defaultInitialQ();
  /// Base-yaw set-point (rad) applied at yaw_step_at_s through the shaping stage. Unset: the yaw
  /// is held at its initial value.
  std::optional<double> base_yaw_target_rad;
  double yaw_step_at_s = 1.0;
  /// World pose the EE moves to along a minimum-jerk path (ee_trajectory.hpp). Unset: the EE is
  /// held at its initial pose.
  std::optional<EeTargetSpec> ee_target;
  AdmittanceSpec admittance;
  /// Override of the controller's YAML gains (same keys as the controller's gains file).
  std::optional<yaml::Node> gains;
  /// The controller's model error (perturbModel) and the truth's added joint friction.
  ModelError model_error;
  NoiseSpec noise;
  SimOverrides sim;
  /// The truth's parameters before the overrides above, model-error friction and noise:
  /// realisticSimParams() with the scenario's `sim:` keys, or SimParams() with `ideal: true`.
  SimParams truth = realisticSimParams();
  int log_decimation = 10;  // one log.csv row every this many 1 kHz control steps
  /// Faults injected between the controller and the truth (fault_injector.hpp); empty: none.
  std::vector<Fault> faults;

  static VectorN defaultInitialQ();
  bool nominalModel() const;
  /// Yaw step size (rad) relative to the initial yaw; 0 without a target.
  double yawStepRad() const;
};

/// Parses a scenario from a YAML node (keys documented in datasets/scenarios/README.md).
/// Throws samfov::Error with a one-line message naming the file and the field.
Scenario parseScenario(const yaml::Node& root);
/// Parses whichever scenario keys `root` has into `s` (the keys a mission file shares with a
/// scenario); the caller has checked which keys are allowed. Throws as parseScenario.
void parseScenarioKeys(const yaml::Node& root, Scenario& s);
/// Loads a scenario file; a missing file, a syntax error or a bad field throws samfov::Error.
Scenario loadScenario(const std::string& path);

const char* toString(BaseMode mode);
const char* toString(ControllerKind kind);

}  // namespace samfov::mission
