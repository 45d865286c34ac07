#include "samfov/mission/scenario.hpp"

#include <cmath>

#include "samfov/core/error.hpp"
#include "samfov/core/rotation.hpp"
#include "samfov/mission/yaml_file_path.hpp"

namespace samfov::mission {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

double positive(const yaml::Node& node, double fallback, const std::string& key) {
  if (!node.has(key)) return fallback;
  const double value = node[key].asDouble();
  if (!(value > 0.0)) node[key].fail("expected a positive number, got " + std::to_string(value));
  return value;
}

double nonNegative(const yaml::Node& node, double fallback, const std::string& key) {
  if (!node.has(key)) return fallback;
  const double value = node[key].asDouble();
  if (value < 0.0) node[key].fail("expected a number >= 0, got " + std::to_string(value));
  return value;
}

std::uint64_t seedValue(const yaml::Node& node, std::uint64_t fallback, const std::string& key) {
  if (!node.has(key)) return fallback;
  const int value = node[key].asInt();
  if (value < 0) node[key].fail("expected an integer >= 0");
  return static_cast<std::uint64_t>(value);
}

}  // namespace

bool Scenario::nominalModel() const {
  const ModelError& e = model_error;
  return e.mass_scale == 1.0 && e.inertia_scale == 1.0 && e.com_offset_m.isZero(0.0) &&
         e.com_offset_random_m == 0.0 && e.friction == 0.0 && e.viscous_friction == 0.0;
}

VectorN Scenario::defaultInitialQ() {
  VectorN q;
  q << 0.0, 0.0, -16.2, 0.0, 68.3, 0.0, 84.5, 0.0;
  return q * kDegToRad;
}

double Scenario::yawStepRad() const {
  return base_yaw_target_rad ? *base_yaw_target_rad - initial_q[0] : 0.0;
}

const char* toString(BaseMode mode) { return mode == BaseMode::kTorque ? "torque" : "admittance"; }

const char* toString(ControllerKind kind) {
  return kind == ControllerKind::kHierarchical ? "hierarchical" : "naive";
}

namespace {

std::vector<Fault> parseFaults(const yaml::Node& list) {
  if (!list.isSequence()) list.fail("expected a list of faults");
  std::vector<Fault> faults;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const yaml::Node f = list.at(i);
    f.requireOnlyKeys({"type", "at_s", "duration_s", "joint", "value", "rate"});
    Fault fault;
    const std::string type = f["type"].asString();
    const FaultKind kinds[] = {FaultKind::kFrozenJoint, FaultKind::kNanReading,
                               FaultKind::kSpike,       FaultKind::kDroppedPeriod,
                               FaultKind::kTorqueLimit, FaultKind::kBaseStall};
    bool known = false;
    for (FaultKind k : kinds) {
      if (type == toString(k)) {
        fault.kind = k;
        known = true;
      }
    }
    if (!known) {
      f["type"].fail(
          "expected frozen_joint, nan_reading, spike, dropped_period, torque_limit or "
          "base_stall, got '" +
          type + "'");
    }
    fault.at_s = nonNegative(f, 0.0, "at_s");
    fault.duration_s = nonNegative(f, 0.0, "duration_s");
    if (f.has("joint")) {
      fault.joint = f["joint"].asInt();
      if (fault.joint < 0 || fault.joint >= kDof) f["joint"].fail("expected a joint index 0..7");
    }
    if (fault.kind == FaultKind::kSpike) {
      fault.value = f["value"].asDouble();  // rad; required
    } else if (fault.kind == FaultKind::kTorqueLimit) {
      fault.value = f["value"].asDouble();
      if (!(fault.value >= 0.0 && fault.value <= 1.0)) {
        f["value"].fail("expected the torque limit's scale in [0, 1]");
      }
    } else if (f.has("value")) {
      f["value"].fail("not used by a " + type + " fault");
    }
    fault.rate = f.getBool("rate", false);
    if (fault.rate && fault.kind != FaultKind::kNanReading) f["rate"].fail("only for nan_reading");
    faults.push_back(fault);
  }
  return faults;
}

}  // namespace

Scenario parseScenario(const yaml::Node& root) {
  Scenario s;
  if (!root.isMap()) root.fail("expected a map of scenario keys");
  root.requireOnlyKeys({"description", "urdf", "mode", "controller", "duration_s", "initial_q_deg",
                        "base_yaw_target_deg", "yaw_step_at_s", "ee_target", "admittance", "gains",
                        "model_error", "noise", "sim", "log_decimation", "faults"});
  parseScenarioKeys(root, s);
  return s;
}

void parseScenarioKeys(const yaml::Node& root, Scenario& s) {
  s.source_file = root.file;
  s.description = root.getString("description", "");
  if (root.has("urdf")) {
    s.urdf_path = existingFilePath(root, "urdf");
  }

  const std::string mode = root.getString("mode", "torque");
  if (mode == "torque") {
    s.mode = BaseMode::kTorque;
  } else if (mode == "admittance") {
    s.mode = BaseMode::kVelocity;
  } else {
    root["mode"].fail("expected 'torque' or 'admittance', got '" + mode + "'");
  }

  const std::string controller = root.getString("controller", "hierarchical");
  if (controller == "hierarchical") {
    s.controller = ControllerKind::kHierarchical;
  } else if (controller == "naive") {
    s.controller = ControllerKind::kNaive;
  } else {
    root["controller"].fail("expected 'hierarchical' or 'naive', got '" + controller + "'");
  }

  s.duration_s = positive(root, s.duration_s, "duration_s");
  if (s.duration_s > 3600.0) root["duration_s"].fail("expected at most 3600 s");

  if (root.has("initial_q_deg")) {
    const std::vector<double> q_deg = root["initial_q_deg"].asDoubles(kDof);
    for (int i = 0; i < kDof; ++i) s.initial_q[i] = q_deg[i] * kDegToRad;
  }

  if (root.has("base_yaw_target_deg")) {
    s.base_yaw_target_rad = root["base_yaw_target_deg"].asDouble() * kDegToRad;
  }
  s.yaw_step_at_s = nonNegative(root, s.yaw_step_at_s, "yaw_step_at_s");
  if (s.base_yaw_target_rad && s.yaw_step_at_s >= s.duration_s) {
    root.has("yaw_step_at_s") ? root["yaw_step_at_s"].fail("expected less than duration_s")
                              : root.fail("duration_s must exceed yaw_step_at_s (default 1.0 s)");
  }

  if (root.has("ee_target")) {
    const yaml::Node target = root["ee_target"];
    target.requireOnlyKeys({"xyz", "rpy_deg", "start_s", "duration_s"});
    EeTargetSpec spec;
    const Eigen::Vector3d xyz = target["xyz"].asVector3();
    if (!target.has("rpy_deg")) target.fail("missing rpy_deg (orientation of the EE target)");
    const Eigen::Vector3d rpy = target["rpy_deg"].asVector3() * kDegToRad;
    spec.T_W_target = makePose(rotationFromRpy(rpy.x(), rpy.y(), rpy.z()), xyz);
    spec.start_s = nonNegative(target, spec.start_s, "start_s");
    spec.duration_s = positive(target, spec.duration_s, "duration_s");
    s.ee_target = spec;
  }

  if (root.has("admittance")) {
    const yaml::Node adm = root["admittance"];
    adm.requireOnlyKeys({"M", "D"});
    s.admittance.inertia = positive(adm, s.admittance.inertia, "M");
    s.admittance.damping = nonNegative(adm, s.admittance.damping, "D");
  }

  if (root.has("gains")) {
    const yaml::Node gains = root["gains"];
    if (!gains.isMap()) gains.fail("expected a map of controller gains");
    s.gains = gains;
  }

  if (root.has("model_error")) {
    const yaml::Node err = root["model_error"];
    err.requireOnlyKeys({"mass_scale", "inertia_scale", "com_offset_m", "com_offset_random_m",
                         "friction", "viscous_friction", "seed"});
    s.model_error.mass_scale = positive(err, 1.0, "mass_scale");
    s.model_error.inertia_scale = positive(err, 1.0, "inertia_scale");
    if (err.has("com_offset_m")) s.model_error.com_offset_m = err["com_offset_m"].asVector3();
    s.model_error.com_offset_random_m = nonNegative(err, 0.0, "com_offset_random_m");
    s.model_error.friction = nonNegative(err, 0.0, "friction");
    s.model_error.viscous_friction = nonNegative(err, 0.0, "viscous_friction");
    s.model_error.seed = seedValue(err, 0, "seed");
  }

  if (root.has("noise")) {
    s.noise.specified = true;
    const yaml::Node noise = root["noise"];
    noise.requireOnlyKeys({"q_std_rad", "qd_std_rad_s", "seed"});
    s.noise.q_std_rad = nonNegative(noise, 0.0, "q_std_rad");
    s.noise.qd_std_rad_s = nonNegative(noise, 0.0, "qd_std_rad_s");
    s.noise.seed = seedValue(noise, s.noise.seed, "seed");
  }

  if (root.has("sim")) {
    const yaml::Node sim = root["sim"];
    sim.requireOnlyKeys({"ideal", "substeps", "base_rate_gain_Nms", "base_torque_limit_Nm",
                         "link_damping", "control_period_s", "command_latency_periods",
                         "measurement_latency_periods", "coulomb_friction_Nm",
                         "viscous_friction_Nms", "q_quantum_rad", "base_torque_lag_s",
                         "elastic_joints", "platform", "imu"});
    s.sim.ideal = sim.getBool("ideal", false);
    SimParams& t = s.truth;
    if (s.sim.ideal) t = SimParams();
    if (sim.has("substeps")) {
      s.sim.substeps = sim["substeps"].asInt();
      if (*s.sim.substeps < 1 || *s.sim.substeps > 1000) {
        sim["substeps"].fail("expected an integer in [1, 1000]");
      }
    }
    if (sim.has("base_rate_gain_Nms")) {
      s.sim.base_rate_gain_Nms = positive(sim, 0.0, "base_rate_gain_Nms");
    }
    if (sim.has("base_torque_limit_Nm")) {
      s.sim.base_torque_limit_Nm = positive(sim, 0.0, "base_torque_limit_Nm");
    }
    if (sim.has("link_damping")) s.sim.link_damping = nonNegative(sim, 0.0, "link_damping");
    t.dt_s = positive(sim, t.dt_s, "control_period_s");
    if (t.dt_s > 0.01) sim["control_period_s"].fail("expected at most 0.01 s");
    const auto latency = [&](const char* key, int fallback) {
      if (!sim.has(key)) return fallback;
      const int value = sim[key].asInt();
      if (value < 0 || value > 32) sim[key].fail("expected an integer in [0, 32]");
      return value;
    };
    t.command_latency_periods = latency("command_latency_periods", t.command_latency_periods);
    t.measurement_latency_periods =
        latency("measurement_latency_periods", t.measurement_latency_periods);
    // Arm friction: one number for every arm joint, or 7 (A1..A6).
    const auto armVector = [&](const yaml::Node& parent, const char* key, VectorN& out) {
      if (!parent.has(key)) return;
      const yaml::Node node = parent[key];
      std::vector<double> values;
      if (node.isSequence()) {
        values = node.asDoubles(7);
      } else {
        values.assign(7, node.asDouble());
      }
      for (int i = 0; i < 7; ++i) {
        if (values[static_cast<std::size_t>(i)] < 0.0) node.fail("expected numbers >= 0");
        out[i + 1] = values[static_cast<std::size_t>(i)];
      }
    };
    armVector(sim, "coulomb_friction_Nm", t.coulomb_friction_Nm);
    armVector(sim, "viscous_friction_Nms", t.viscous_friction_Nms);
    t.q_quantum_rad = nonNegative(sim, t.q_quantum_rad, "q_quantum_rad");
    t.base_torque_lag_s = nonNegative(sim, t.base_torque_lag_s, "base_torque_lag_s");
    if (sim.has("elastic_joints")) {
      const yaml::Node e = sim["elastic_joints"];
      e.requireOnlyKeys({"enabled", "stiffness_Nm_rad", "torque_bandwidth_hz",
                         "torque_damping_ratio", "intrinsic_damping_Nms"});
      t.elastic.enabled = e.getBool("enabled", true);
      if (e.has("stiffness_Nm_rad")) {
        VectorN k = VectorN::Zero();
        k.tail<7>() = t.elastic.stiffness_Nm_rad;
        armVector(e, "stiffness_Nm_rad", k);
        if ((k.tail<7>().array() <= 0.0).any()) e["stiffness_Nm_rad"].fail("expected numbers > 0");
        t.elastic.stiffness_Nm_rad = k.tail<7>();
      }
      t.elastic.torque_bandwidth_hz =
          positive(e, t.elastic.torque_bandwidth_hz, "torque_bandwidth_hz");
      t.elastic.torque_damping_ratio =
          nonNegative(e, t.elastic.torque_damping_ratio, "torque_damping_ratio");
      t.elastic.intrinsic_damping_Nms =
          nonNegative(e, t.elastic.intrinsic_damping_Nms, "intrinsic_damping_Nms");
    }
    if (sim.has("platform")) {
      const yaml::Node pl = sim["platform"];
      pl.requireOnlyKeys({"suspended", "cable_length_m", "torsion_stiffness_Nm_rad",
                          "torsion_damping_Nms", "damper_stiffness_Nm_rad", "damper_damping_Nms",
                          "damper_force_limit_N"});
      SimParams::Suspension& c = t.suspension;
      c.enabled = pl.getBool("suspended", c.enabled);
      c.cable_length_m = positive(pl, c.cable_length_m, "cable_length_m");
      c.torsion_stiffness_Nm_rad =
          nonNegative(pl, c.torsion_stiffness_Nm_rad, "torsion_stiffness_Nm_rad");
      c.torsion_damping_Nms = nonNegative(pl, c.torsion_damping_Nms, "torsion_damping_Nms");
      c.damper_stiffness_Nm_rad =
          nonNegative(pl, c.damper_stiffness_Nm_rad, "damper_stiffness_Nm_rad");
      c.damper_damping_Nms = nonNegative(pl, c.damper_damping_Nms, "damper_damping_Nms");
      c.damper_force_limit_N = nonNegative(pl, c.damper_force_limit_N, "damper_force_limit_N");
    }
    if (sim.has("imu")) {
      const yaml::Node imu = sim["imu"];
      imu.requireOnlyKeys({"tilt_noise_std_deg", "tilt_bias_deg", "rate_noise_std_deg_s", "seed"});
      t.imu_tilt_noise_std_rad =
          nonNegative(imu, t.imu_tilt_noise_std_rad / kDegToRad, "tilt_noise_std_deg") * kDegToRad;
      t.imu_tilt_bias_rad =
          nonNegative(imu, t.imu_tilt_bias_rad / kDegToRad, "tilt_bias_deg") * kDegToRad;
      t.imu_rate_noise_std_rad_s =
          nonNegative(imu, t.imu_rate_noise_std_rad_s / kDegToRad, "rate_noise_std_deg_s") *
          kDegToRad;
      t.imu_seed = seedValue(imu, t.imu_seed, "seed");
    }
  }

  if (root.has("log_decimation")) {
    s.log_decimation = root["log_decimation"].asInt();
    if (s.log_decimation < 1) root["log_decimation"].fail("expected an integer >= 1");
  }
  if (root.has("faults")) s.faults = parseFaults(root["faults"]);
}

Scenario loadScenario(const std::string& path) { return parseScenario(yaml::loadFile(path)); }

}  // namespace samfov::mission
