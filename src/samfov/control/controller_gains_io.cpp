#include "samfov/control/controller_gains_io.hpp"

#include <cmath>
#include <sstream>

#include "samfov/core/error.hpp"
#include "samfov/core/yaml_util.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace samfov {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

double nonNegative(const yaml::Node& parent, const char* key, double fallback) {
  if (!parent.has(key)) return fallback;
  const yaml::Node node = parent[key];
  const double value = node.asDouble();
  if (value < 0.0) node.fail("expected a number >= 0");
  return value;
}

double positive(const yaml::Node& parent, const char* key, double fallback) {
  if (!parent.has(key)) return fallback;
  const yaml::Node node = parent[key];
  const double value = node.asDouble();
  if (!(value > 0.0)) node.fail("expected a number > 0");
  return value;
}

// A diagonal: either one number for every axis or exactly N numbers, all >= 0.
template <int N>
Eigen::Matrix<double, N, 1> diagonal(const yaml::Node& parent, const char* key,
                                     const Eigen::Matrix<double, N, 1>& fallback) {
  if (!parent.has(key)) return fallback;
  const yaml::Node node = parent[key];
  Eigen::Matrix<double, N, 1> out;
  if (node.isSequence()) {
    const std::vector<double> values = node.asDoubles(N);
    for (int i = 0; i < N; ++i) out[i] = values[i];
  } else {
    out.setConstant(node.asDouble());
  }
  if ((out.array() < 0.0).any()) node.fail("expected numbers >= 0");
  return out;
}

std::string list(const double* values, int n) {
  std::ostringstream out;
  out.precision(10);
  out << "[";
  for (int i = 0; i < n; ++i) out << (i ? ", " : "") << values[i];
  out << "]";
  return out.str();
}

}  // namespace

ControllerGains readControllerGains(const yaml::Node& node, const ControllerGains& base) {
  ControllerGains g = base;
  if (!node.isMap()) node.fail("expected a map of gain sections");
  node.requireOnlyKeys(
      {"ee", "yaw", "elbow", "admittance", "safety", "shaper", "observer", "platform"});
  if (node.has("ee")) {
    const yaml::Node ee = node["ee"];
    ee.requireOnlyKeys({"K_P", "K_O", "K_D", "feedforward"});
    g.ee.K_P = diagonal<3>(ee, "K_P", g.ee.K_P);
    g.ee.K_O = diagonal<3>(ee, "K_O", g.ee.K_O);
    g.ee.K_D = diagonal<6>(ee, "K_D", g.ee.K_D);
    g.ee.feedforward = ee.getBool("feedforward", g.ee.feedforward);
  }
  if (node.has("yaw")) {
    const yaml::Node yaw = node["yaw"];
    yaw.requireOnlyKeys({"K_O", "K_D", "feedforward"});
    g.yaw.K_O = nonNegative(yaw, "K_O", g.yaw.K_O);
    g.yaw.K_D = nonNegative(yaw, "K_D", g.yaw.K_D);
    g.yaw.feedforward = yaw.getBool("feedforward", g.yaw.feedforward);
  }
  if (node.has("elbow")) {
    const yaml::Node elbow = node["elbow"];
    elbow.requireOnlyKeys({"K_D", "limit_margin_deg", "limit_stiffness"});
    g.elbow.K_D = nonNegative(elbow, "K_D", g.elbow.K_D);
    g.elbow.limit_margin_rad =
        nonNegative(elbow, "limit_margin_deg", g.elbow.limit_margin_rad / kDegToRad) * kDegToRad;
    g.elbow.limit_stiffness = nonNegative(elbow, "limit_stiffness", g.elbow.limit_stiffness);
  }
  if (node.has("admittance")) {
    const yaml::Node adm = node["admittance"];
    adm.requireOnlyKeys({"M", "D", "damping_on"});
    g.admittance.inertia = positive(adm, "M", g.admittance.inertia);
    g.admittance.damping = nonNegative(adm, "D", g.admittance.damping);
    if (adm.has("damping_on")) {
      const std::string on = adm["damping_on"].asString();
      if (on == "measured_rate") {
        g.admittance.damping_on = AdmittanceDamping::kMeasuredRate;
      } else if (on == "commanded_rate") {
        g.admittance.damping_on = AdmittanceDamping::kCommandedRate;
      } else {
        adm["damping_on"].fail("expected 'measured_rate' or 'commanded_rate', got '" + on + "'");
      }
    }
  }
  if (node.has("observer")) {
    const yaml::Node ob = node["observer"];
    ob.requireOnlyKeys({"enabled", "gain", "limit_Nm", "delay_periods"});
    g.observer.enabled = ob.getBool("enabled", g.observer.enabled);
    g.observer.gain = positive(ob, "gain", g.observer.gain);
    g.observer.limit_Nm = diagonal<kDof>(ob, "limit_Nm", g.observer.limit_Nm);
    if (ob.has("delay_periods")) {
      const int delay = ob["delay_periods"].asInt();
      if (delay < 0 || delay > 16) ob["delay_periods"].fail("expected an integer in [0, 16]");
      g.observer.delay_periods = delay;
    }
  }
  if (node.has("platform")) {
    const yaml::Node pl = node["platform"];
    pl.requireOnlyKeys({"use_imu", "imu_filter_time_s", "suspension_point_m"});
    g.platform.use_imu = pl.getBool("use_imu", g.platform.use_imu);
    g.platform.imu_filter_time_s =
        nonNegative(pl, "imu_filter_time_s", g.platform.imu_filter_time_s);
    if (pl.has("suspension_point_m")) g.platform.p_W_S = pl["suspension_point_m"].asVector3();
  }
  if (node.has("safety")) {
    const yaml::Node s = node["safety"];
    s.requireOnlyKeys({"safe_damping", "rank_loss_threshold", "damping_threshold", "damping_max",
                       "effort_scale"});
    g.safety.safe_damping = diagonal<kDof>(s, "safe_damping", g.safety.safe_damping);
    g.safety.rank_loss_threshold = positive(s, "rank_loss_threshold", g.safety.rank_loss_threshold);
    g.safety.damping_threshold = positive(s, "damping_threshold", g.safety.damping_threshold);
    g.safety.damping_max = nonNegative(s, "damping_max", g.safety.damping_max);
    g.safety.effort_scale = positive(s, "effort_scale", g.safety.effort_scale);
    if (g.safety.rank_loss_threshold >= 1.0) {
      s["rank_loss_threshold"].fail("expected a number in (0, 1)");
    }
    if (g.safety.damping_threshold >= 1.0)
      s["damping_threshold"].fail("expected a number in (0, 1)");
    if (g.safety.effort_scale > 1.0) s["effort_scale"].fail("expected a number in (0, 1]");
  }
  if (node.has("shaper")) {
    const yaml::Node sh = node["shaper"];
    sh.requireOnlyKeys(
        {"max_rate_deg_s", "max_accel_deg_s2", "min_duration_s", "joint_limit_margin_deg"});
    g.shaper.max_rate = positive(sh, "max_rate_deg_s", g.shaper.max_rate / kDegToRad) * kDegToRad;
    g.shaper.max_accel =
        positive(sh, "max_accel_deg_s2", g.shaper.max_accel / kDegToRad) * kDegToRad;
    g.shaper.min_duration = nonNegative(sh, "min_duration_s", g.shaper.min_duration);
    g.shaper.joint_limit_margin_rad =
        nonNegative(sh, "joint_limit_margin_deg", g.shaper.joint_limit_margin_rad / kDegToRad) *
        kDegToRad;
  }
  return g;
}

ControllerGains loadControllerGains(const std::string& path) {
  const yaml::Node root = yaml::loadFile(path);
  if (!root.node.IsDefined() || root.node.IsNull()) return ControllerGains{};
  return readControllerGains(root);
}

std::string controllerGainsToYaml(const ControllerGains& g) {
  std::ostringstream out;
  out.precision(10);
  out << "ee:\n"
      << "  K_P: " << list(g.ee.K_P.data(), 3) << "\n"
      << "  K_O: " << list(g.ee.K_O.data(), 3) << "\n"
      << "  K_D: " << list(g.ee.K_D.data(), 6) << "\n"
      << "  feedforward: " << (g.ee.feedforward ? "true" : "false") << "\n"
      << "yaw:\n"
      << "  K_O: " << g.yaw.K_O << "\n"
      << "  K_D: " << g.yaw.K_D << "\n"
      << "  feedforward: " << (g.yaw.feedforward ? "true" : "false") << "\n"
      << "elbow:\n"
      << "  K_D: " << g.elbow.K_D << "\n"
      << "  limit_margin_deg: " << g.elbow.limit_margin_rad / kDegToRad << "\n"
      << "  limit_stiffness: " << g.elbow.limit_stiffness << "\n"
      << "admittance:\n"
      << "  M: " << g.admittance.inertia << "\n"
      << "  D: " << g.admittance.damping << "\n"
      << "  damping_on: "
      << (g.admittance.damping_on == AdmittanceDamping::kMeasuredRate ? "measured_rate"
                                                                      : "commanded_rate")
      << "\n"
      << "safety:\n"
      << "  safe_damping: " << list(g.safety.safe_damping.data(), kDof) << "\n"
      << "  rank_loss_threshold: " << g.safety.rank_loss_threshold << "\n"
      << "  damping_threshold: " << g.safety.damping_threshold << "\n"
      << "  damping_max: " << g.safety.damping_max << "\n"
      << "  effort_scale: " << g.safety.effort_scale << "\n"
      << "shaper:\n"
      << "  max_rate_deg_s: " << g.shaper.max_rate / kDegToRad << "\n"
      << "  max_accel_deg_s2: " << g.shaper.max_accel / kDegToRad << "\n"
      << "  min_duration_s: " << g.shaper.min_duration << "\n"
      << "  joint_limit_margin_deg: " << g.shaper.joint_limit_margin_rad / kDegToRad << "\n"
      << "observer:\n"
      << "  enabled: " << (g.observer.enabled ? "true" : "false") << "\n"
      << "  gain: " << g.observer.gain << "\n"
      << "  limit_Nm: " << list(g.observer.limit_Nm.data(), kDof) << "\n"
      << "  delay_periods: " << g.observer.delay_periods << "\n"
      << "platform:\n"
      << "  use_imu: " << (g.platform.use_imu ? "true" : "false") << "\n"
      << "  imu_filter_time_s: " << g.platform.imu_filter_time_s << "\n"
      << "  suspension_point_m: " << list(g.platform.p_W_S.data(), 3) << "\n";
  return out.str();
}

std::string defaultControllerGainsPath() { return modelsDir() + "/controller/default_gains.yaml"; }

}  // namespace samfov
