#include "samfov/model/model_error.hpp"

#include <cmath>
#include <random>

namespace samfov {

RobotModel perturbModel(const RobotModel& truth, const ModelError& error) {
  RobotModel model = truth;
  std::mt19937_64 rng(error.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Body& b : model.bodies) {
    b.mass *= error.mass_scale;
    b.inertia_com *= error.inertia_scale;
    // Uniform direction on the sphere: a normalised isotropic Gaussian vector.
    Eigen::Vector3d direction(normal(rng), normal(rng), normal(rng));
    const double norm = direction.norm();
    direction = norm > 0.0 ? Eigen::Vector3d(direction / norm) : Eigen::Vector3d::UnitX();
    b.com += error.com_offset_m + error.com_offset_random_m * direction;
  }
  return model;
}

}  // namespace samfov
