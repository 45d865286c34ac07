#pragma once
/// @file
/// Shared helpers of the model tests: the default model and reproducible random states.

#include <random>

#include "samfov/model/robot_model.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace samfov::test {

inline std::string samUrdfPath() { return std::string(SAMFOV_SOURCE_DIR) + "/models/sam.urdf"; }

inline const RobotModel& samModel() {
  static const RobotModel model = loadUrdf(samUrdfPath());
  return model;
}

/// Joint angles uniform within the joint limits.
inline VectorN randomConfiguration(const RobotModel& model, std::mt19937& rng) {
  VectorN q;
  for (int i = 0; i < kDof; ++i) {
    std::uniform_real_distribution<double> u(model.bodies[i].limits.lower,
                                             model.bodies[i].limits.upper);
    q[i] = u(rng);
  }
  return q;
}

/// Joint rates uniform within +-`scale` times the velocity limits.
inline VectorN randomVelocity(const RobotModel& model, std::mt19937& rng, double scale = 1.0) {
  VectorN qd;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < kDof; ++i) qd[i] = scale * model.bodies[i].limits.velocity * u(rng);
  return qd;
}

}  // namespace samfov::test
