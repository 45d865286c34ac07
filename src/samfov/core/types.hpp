#pragma once
/// @file
/// Fixed-size Eigen types for the 8-DoF SAM (base yaw + 7-DoF LWR4+). Real-time code uses only these.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace samfov {

/// Degrees of freedom: q[0] is the base yaw, q[1..7] are A1, A2, E1, A3, A4, A5, A6.
inline constexpr int kDof = 8;
/// Index of the elbow joint E1, which the third task damps (the paper's q4, counting from 1).
inline constexpr int kElbowJoint = 3;

using VectorN = Eigen::Matrix<double, kDof, 1>;
using MatrixN = Eigen::Matrix<double, kDof, kDof>;
using Matrix6N = Eigen::Matrix<double, 6, kDof>;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

}  // namespace samfov
