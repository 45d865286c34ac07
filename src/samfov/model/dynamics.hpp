#pragma once
/// @file
/// Rigid-body dynamics of the 8-DoF chain, M(q) qdd + C(q, qd) qd + g(q) = tau, in the
/// Featherstone world-frame formulation. Allocation-free; results go to RobotData.

#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov {

/// Mass matrix by the composite-rigid-body algorithm (CRBA).
const MatrixN& computeMassMatrix(const RobotModel& model, RobotData& data,
                                 const VectorN& q) noexcept;

/// Inverse dynamics by the recursive Newton-Euler algorithm, including gravity.
const VectorN& rnea(const RobotModel& model, RobotData& data, const VectorN& q, const VectorN& qd,
                    const VectorN& qdd) noexcept;

/// Gravity torques g(q).
const VectorN& computeGravity(const RobotModel& model, RobotData& data, const VectorN& q) noexcept;

/// The Christoffel-consistent Coriolis matrix (Echeandia & Wensing 2021, Alg. 1), so that
/// Mdot = C + C^T and C qd = rnea(q, qd, 0) - g(q).
const MatrixN& computeCoriolisMatrix(const RobotModel& model, RobotData& data, const VectorN& q,
                                     const VectorN& qd) noexcept;

/// M, C and g in one pass over the kinematics (the controller's per-step call).
void computeAllTerms(const RobotModel& model, RobotData& data, const VectorN& q,
                     const VectorN& qd) noexcept;

/// Kinetic energy 1/2 qd^T M qd plus potential energy; needs computeMassMatrix at q.
double mechanicalEnergy(const RobotModel& model, RobotData& data, const VectorN& q,
                        const VectorN& qd) noexcept;

}  // namespace samfov
