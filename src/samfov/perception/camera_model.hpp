#pragma once
/// @file
/// Pinhole camera with OpenCV's radial-tangential ("radtan", plumb-bob) distortion, k1 k2 p1 p2 k3.
/// No OpenCV in this header: renderer, calibration and FoV code use it on their own.
///
/// Pixel convention: OpenCV's. The centre of the top-left pixel is (0, 0), so a pixel (col, row)
/// covers [col - 0.5, col + 0.5] x [row - 0.5, row + 0.5]. The camera frame C is optical: x right,
/// y down, z forward.
///
/// Distortion (OpenCV, `projectPoints`): with x = X/Z, y = Y/Z, r2 = x^2 + y^2,
///   x_d = x (1 + k1 r2 + k2 r2^2 + k3 r2^3) + 2 p1 x y + p2 (r2 + 2 x^2)
///   y_d = y (1 + k1 r2 + k2 r2^2 + k3 r2^3) + p1 (r2 + 2 y^2) + 2 p2 x y
///   u = fx x_d + cx,  v = fy y_d + cy.

#include <array>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace samfov {

struct CameraModel {
  std::string name;
  int width = 0;
  int height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  /// k1 k2 p1 p2 k3 (OpenCV radtan order).
  std::array<double, 5> distortion{0.0, 0.0, 0.0, 0.0, 0.0};
  /// Camera pose in the body it is mounted on: T_B_C for cam0 (platform), T_F_C for cam1 (flange).
  Eigen::Isometry3d T_mount_C = Eigen::Isometry3d::Identity();
  /// "platform" | "lwr_flange": the robot frame T_mount_C is relative to. Empty when the camera
  /// has no extrinsics (an intrinsics-only file); then T_mount_C means nothing.
  std::string mount_frame;

  Eigen::Matrix3d K() const;
  bool hasDistortion() const;
  /// Horizontal field of view in radians (of the undistorted pinhole).
  double horizontalFovRad() const;
};

/// A pinhole camera with the given size and horizontal field of view, principal point at the
/// image centre ((w-1)/2, (h-1)/2 in OpenCV's convention), square pixels, no distortion.
CameraModel makePinholeCamera(int width, int height, double hfov_rad);

/// Distorted normalised coordinates of an undistorted normalised point (x, y) = (X/Z, Y/Z).
Eigen::Vector2d distortNormalized(const CameraModel& cam, const Eigen::Vector2d& xy);
/// Jacobian d(x_d, y_d) / d(x, y) of distortNormalized.
Eigen::Matrix2d distortNormalizedJacobian(const CameraModel& cam, const Eigen::Vector2d& xy);
/// Inverse of distortNormalized by Gauss-Newton from (x_d, y_d) (converges for realistic lenses).
/// Returns false if it does not converge to 1e-12 within the iteration budget.
bool undistortNormalized(const CameraModel& cam, const Eigen::Vector2d& xy_distorted,
                         Eigen::Vector2d* xy);

/// Projects p_C (camera frame) to the distorted image. Returns false (uv untouched) if the
/// point is not in front of the camera (Z <= 1e-9).
bool project(const CameraModel& cam, const Eigen::Vector3d& p_C, Eigen::Vector2d* uv);
/// Projects with distortion and gives the Jacobian d(uv)/d(p_C) (2x3). False behind the camera.
bool project(const CameraModel& cam, const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
             Eigen::Matrix<double, 2, 3>* J_uv_p);
/// Pinhole projection without distortion (p_C must have Z > 0).
Eigen::Vector2d projectUndistorted(const CameraModel& cam, const Eigen::Vector3d& p_C);
/// Jacobian d(uv)/d(p_C) of projectUndistorted.
Eigen::Matrix<double, 2, 3> projectUndistortedJacobian(const CameraModel& cam,
                                                       const Eigen::Vector3d& p_C);
/// Jacobian d(uv)/d(intrinsics) of the distorted projection, columns
/// fx fy cx cy k1 k2 p1 p2 k3 (for calibration).
Eigen::Matrix<double, 2, 9> projectIntrinsicsJacobian(const CameraModel& cam,
                                                      const Eigen::Vector3d& p_C);

/// Ray through a (distorted) pixel, normalised to z = 1, undistorting iteratively.
Eigen::Vector3d unproject(const CameraModel& cam, const Eigen::Vector2d& uv);
/// Undistorted pixel (the pinhole image of the same ray) of a distorted pixel.
Eigen::Vector2d undistortPixel(const CameraModel& cam, const Eigen::Vector2d& uv);

/// The same camera with its image scaled by `factor` (e.g. 0.5 for half resolution), keeping
/// OpenCV's pixel-centre convention: c' = (c + 0.5) * factor - 0.5.
CameraModel scaledCamera(const CameraModel& cam, double factor);

}  // namespace samfov
