#pragma once
/// @file
/// Spatial-vector algebra (Featherstone). Inside `model`, spatial vectors are angular first,
/// `[w; v]`; every public task-space API is linear first `[v; w]` (as KDL). Convert only through
/// the named functions below, never by ad-hoc slicing.

#include "samfov/core/types.hpp"

namespace samfov {

/// Skew-symmetric matrix: skew(a) * b == a.cross(b).
inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

/// Spatial motion cross product matrix crm(v) for v = [w; u] (angular first): crm(v) m = v x m.
inline Matrix6 crm(const Vector6& v) {
  Matrix6 x = Matrix6::Zero();
  const Eigen::Matrix3d wx = skew(v.head<3>());
  x.topLeftCorner<3, 3>() = wx;
  x.bottomRightCorner<3, 3>() = wx;
  x.bottomLeftCorner<3, 3>() = skew(v.tail<3>());
  return x;
}

/// Spatial force cross product matrix crf(v) = -crm(v)^T: crf(v) f = v x* f.
inline Matrix6 crf(const Vector6& v) { return -crm(v).transpose(); }

/// icrf(f): the matrix with icrf(f) v == crf(v) f for every motion vector v.
inline Matrix6 icrf(const Vector6& f) {
  // crf(v) f = [w x n + u x g; w x g] for f = [n; g], v = [w; u]
  //          = [-n x w - g x u; -g x w].
  Matrix6 x = Matrix6::Zero();
  x.topLeftCorner<3, 3>() = -skew(f.head<3>());
  x.topRightCorner<3, 3>() = -skew(f.tail<3>());
  x.bottomLeftCorner<3, 3>() = -skew(f.tail<3>());
  return x;
}

/// Spatial inertia (angular first) of a rigid body with mass m, centre of mass c and rotational
/// inertia I_c about the COM, all expressed in the frame whose origin the spatial vectors use.
inline Matrix6 spatialInertia(double mass, const Eigen::Vector3d& com,
                              const Eigen::Matrix3d& inertia_com) {
  Matrix6 inertia;
  const Eigen::Matrix3d cx = skew(com);
  inertia.topLeftCorner<3, 3>() = inertia_com - mass * cx * cx;
  inertia.topRightCorner<3, 3>() = mass * cx;
  inertia.bottomLeftCorner<3, 3>() = -mass * cx;
  inertia.bottomRightCorner<3, 3>() = mass * Eigen::Matrix3d::Identity();
  return inertia;
}

/// Swaps the halves of a 6-row block: angular-first <-> linear-first. The same function converts
/// in both directions, and it is the only place the halves are exchanged.
template <typename Derived>
inline Eigen::Matrix<double, 6, Derived::ColsAtCompileTime> swapLinearAngular(
    const Eigen::MatrixBase<Derived>& m) {
  Eigen::Matrix<double, 6, Derived::ColsAtCompileTime> out(6, m.cols());
  out.template topRows<3>() = m.template bottomRows<3>();
  out.template bottomRows<3>() = m.template topRows<3>();
  return out;
}

}  // namespace samfov
