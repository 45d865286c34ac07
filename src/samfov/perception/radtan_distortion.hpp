#pragma once
/// @file
/// OpenCV's radial-tangential ("radtan", plumb-bob) lens distortion, written once for every user:
/// the camera model and the renderer's lens map (double), the box-pose and calibration cost
/// functions (ceres::Jet). Header-only and dependency-free (no Eigen, OpenCV or Ceres) so that it
/// can be instantiated with any scalar that has +, - and *.
///
/// With r2 = x^2 + y^2 and d = (k1, k2, p1, p2, k3) (OpenCV's order, `projectPoints`):
///   x_d = x (1 + k1 r2 + k2 r2^2 + k3 r2^3) + 2 p1 x y + p2 (r2 + 2 x^2)
///   y_d = y (1 + k1 r2 + k2 r2^2 + k3 r2^3) + p1 (r2 + 2 y^2) + 2 p2 x y

namespace samfov {

/// Distorted normalised coordinates (x_d, y_d) of the undistorted normalised point (x, y) =
/// (X/Z, Y/Z). `d` holds k1 k2 p1 p2 k3; its scalar D may differ from T (double coefficients
/// with ceres::Jet points).
template <typename T, typename D>
void distortRadtan(const D* d, const T& x, const T& y, T* x_d, T* y_d) {
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  *x_d = x * radial + T(2) * d[2] * x * y + d[3] * (r2 + T(2) * x * x);
  *y_d = y * radial + d[2] * (r2 + T(2) * y * y) + T(2) * d[3] * x * y;
}

/// distortRadtan and its Jacobian d(x_d, y_d)/d(x, y), row-major:
/// J = [dx_d/dx, dx_d/dy, dy_d/dx, dy_d/dy].
template <typename T>
void distortRadtan(const T* d, const T& x, const T& y, T* x_d, T* y_d, T J[4]) {
  distortRadtan(d, x, y, x_d, y_d);
  const T k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
  const T dradial_dr2 = k1 + r2 * (T(2) * k2 + T(3) * k3 * r2);
  const T cross = T(2) * x * y * dradial_dr2 + T(2) * p1 * x + T(2) * p2 * y;
  J[0] = radial + T(2) * x * x * dradial_dr2 + T(2) * p1 * y + T(6) * p2 * x;
  J[1] = cross;
  J[2] = cross;
  J[3] = radial + T(2) * y * y * dradial_dr2 + T(6) * p1 * y + T(2) * p2 * x;
}

}  // namespace samfov
