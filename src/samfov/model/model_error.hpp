#pragma once
/// @file
/// The controller's model is not the truth: a scenario perturbs the inertial parameters the
/// controller is given (mass, inertia, COM), while the simulator keeps the unperturbed truth and
/// adds joint friction to it (see sim::SimParams and applyModelErrorFriction in
/// samfov/sim/bullet_simulator.hpp).

#include <cstdint>

#include "samfov/model/robot_model.hpp"

namespace samfov {

struct ModelError {
  /// Every body's mass is multiplied by this.
  double mass_scale = 1.0;
  /// Every body's rotational inertia about its COM is multiplied by this (independent of
  /// mass_scale, so inertia_scale = 1 with mass_scale = 1.1 keeps inertia_com unchanged).
  double inertia_scale = 1.0;
  /// A fixed COM shift added to every body's COM, in that body's frame, m.
  Eigen::Vector3d com_offset_m = Eigen::Vector3d::Zero();
  /// A COM shift of this length, m, in a random direction drawn per body from `seed` (uniform
  /// on the sphere); added on top of com_offset_m.
  double com_offset_random_m = 0.0;
  /// Coulomb friction, Nm, that the simulator adds to each arm joint (q[1..7]) of the TRUTH.
  /// The controller's model never contains it; perturbModel ignores it.
  double friction = 0.0;
  /// Viscous friction, Nm s/rad, that the simulator adds to each arm joint of the truth.
  double viscous_friction = 0.0;
  std::uint64_t seed = 0;
};

/// The controller's model: a copy of `truth` with masses, inertias and COMs perturbed as
/// `error` says. Kinematics, limits, frames and capsules are unchanged. Deterministic for a seed.
RobotModel perturbModel(const RobotModel& truth, const ModelError& error);

}  // namespace samfov
