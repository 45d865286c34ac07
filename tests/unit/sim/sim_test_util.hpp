#pragma once
/// @file
/// Shared helpers of the simulator tests: the SAM truth model and reproducible states.

#include <random>
#include <string>

#include "samfov/model/robot_model.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace samfov::simtest {

inline const RobotModel& samModel() {
  static const RobotModel model = loadUrdf(std::string(SAMFOV_SOURCE_DIR) + "/models/sam.urdf");
  return model;
}

/// Joint angles uniform within `fraction` of the joint limits.
inline VectorN randomConfiguration(const RobotModel& model, std::mt19937& rng,
                                   double fraction = 0.9) {
  VectorN q;
  for (int i = 0; i < kDof; ++i) {
    std::uniform_real_distribution<double> u(fraction * model.bodies[i].limits.lower,
                                             fraction * model.bodies[i].limits.upper);
    q[i] = u(rng);
  }
  return q;
}

/// Joint rates uniform within +-`scale` times the velocity limits.
inline VectorN randomVelocity(const RobotModel& model, std::mt19937& rng, double scale) {
  VectorN qd;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < kDof; ++i) qd[i] = scale * model.bodies[i].limits.velocity * u(rng);
  return qd;
}

/// A bent, non-singular arm pose away from the joint limits (degrees in the comment:
/// yaw 0, A1 20, A2 40, E1 10, A3 -70, A4 15, A5 30, A6 0).
inline VectorN bentPose() {
  VectorN q;
  q << 0.0, 0.35, 0.70, 0.17, -1.22, 0.26, 0.52, 0.0;
  return q;
}

}  // namespace samfov::simtest
