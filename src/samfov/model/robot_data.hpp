#pragma once
/// @file
/// RobotData: the scratch space of the model algorithms (Pinocchio's Data). Allocate one per
/// thread; every algorithm writes its results here and allocates nothing.
///
/// Internal spatial quantities are world-frame, angular first [w; v], referred to W's origin.

#include <array>

#include "samfov/core/types.hpp"

namespace samfov {

struct RobotData {
  // Kinematics (forwardKinematics)
  std::array<Eigen::Isometry3d, kDof> T_W_body;
  std::array<Vector6, kDof> S;     // joint motion subspace (world, angular first)
  std::array<Vector6, kDof> v;     // body spatial velocity (world)
  std::array<Vector6, kDof> Sdot;  // d/dt S = crm(v) S
  std::array<Matrix6, kDof> I;     // body spatial inertia (world)

  // Dynamics scratch
  std::array<Vector6, kDof> a;
  std::array<Vector6, kDof> f;
  std::array<Matrix6, kDof> Ic;  // composite inertia of the subtree

  // Results
  MatrixN M = MatrixN::Zero();  // mass matrix (computeMassMatrix)
  MatrixN C = MatrixN::Zero();  // Christoffel-consistent Coriolis matrix (computeCoriolisMatrix)
  VectorN g = VectorN::Zero();  // gravity torques (computeGravity)
  VectorN tau = VectorN::Zero();  // inverse dynamics (rnea)

  RobotData();
};

}  // namespace samfov
