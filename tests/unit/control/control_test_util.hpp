#pragma once
// Shared helpers of the control tests: the SAM model, a bent default configuration and an RK4
// integration of the model's own forward dynamics qdd = M^-1 (tau - C qd - g).

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

#include "samfov/control/controller_gains.hpp"
#include "samfov/core/types.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace samfov::test {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// The paper's control law without the disturbance observer (an addition beyond the paper): the
/// identities of the decoupling, checked in continuous time (the controller evaluated at every
/// RK4 stage, where a discrete-time observer has no meaning), are those of this law.
inline ControllerGains paperGains() {
  ControllerGains gains;
  gains.observer.enabled = false;
  return gains;
}

inline const RobotModel& samModel() {
  static const RobotModel model = loadUrdf(defaultUrdfPath());
  return model;
}

/// models/sam.urdf with the lwr_mount joint's origin xyz replaced by `xyz` (whatever the default
/// mount is), loaded as `name`.
inline RobotModel samModelWithMount(const std::string& xyz, const std::string& name) {
  std::ifstream file(defaultUrdfPath());
  std::stringstream text;
  text << file.rdbuf();
  std::string xml = text.str();
  const std::string key = "<origin xyz=\"";
  const std::size_t joint = xml.find("<joint name=\"lwr_mount\"");
  const std::size_t origin = joint == std::string::npos ? joint : xml.find(key, joint);
  if (origin == std::string::npos) throw std::runtime_error("lwr_mount origin not found");
  const std::size_t begin = origin + key.size();
  xml.replace(begin, xml.find('"', begin) - begin, xyz);
  return loadUrdfString(xml, name);
}

/// A second SAM geometry: the arm mounted 0.3 m off the yaw axis on the other side and 0.15 m
/// below the platform (models/sam.urdf: 0.15 m off, 0.30 m below), so the decoupling tests do not
/// hold for one mount only. Any off-axis mount couples the yaw to the tool tip
/// (J1 M^-1 e_0 != 0); a coaxial one would not.
inline const RobotModel& offsetMountModel() {
  static const RobotModel model = samModelWithMount("0.3 0 -0.15", "sam_offset_mount.urdf");
  return model;
}

/// q_deg = [0, 0, -16.2, 0, 68.3, 0, 84.5, 0], the default start: bent, away from singularities
/// (tool tip at (0.35, 0, 0.37) m, 7 cm above the hole, peg pointing down).
inline VectorN bentConfiguration() {
  VectorN q;
  q << 0, 0, -16.2, 0, 68.3, 0, 84.5, 0;
  return q * kDeg;
}

inline VectorN forwardDynamics(const RobotModel& model, RobotData& data, const VectorN& q,
                               const VectorN& qd, const VectorN& tau) {
  computeAllTerms(model, data, q, qd);
  return data.M.llt().solve(tau - data.C * qd - data.g);
}

/// One RK4 step of the rigid-body dynamics; `torque(q, qd)` is evaluated at every stage.
inline void rk4Step(const RobotModel& model, RobotData& data, double dt, VectorN& q, VectorN& qd,
                    const std::function<VectorN(const VectorN&, const VectorN&)>& torque) {
  const auto f = [&](const VectorN& qq, const VectorN& vv) {
    return forwardDynamics(model, data, qq, vv, torque(qq, vv));
  };
  const VectorN k1v = f(q, qd);
  const VectorN k1q = qd;
  const VectorN k2v = f(q + 0.5 * dt * k1q, qd + 0.5 * dt * k1v);
  const VectorN k2q = qd + 0.5 * dt * k1v;
  const VectorN k3v = f(q + 0.5 * dt * k2q, qd + 0.5 * dt * k2v);
  const VectorN k3q = qd + 0.5 * dt * k2v;
  const VectorN k4v = f(q + dt * k3q, qd + dt * k3v);
  const VectorN k4q = qd + dt * k3v;
  q += dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
  qd += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

inline double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

}  // namespace samfov::test
