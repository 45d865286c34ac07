#pragma once
// Test helpers for perception on renders of src/samfov/render: the default cam0, a grey view of
// a render, and camera poses around the box.
#include <cmath>
#include <string>

#include "samfov/model/scene.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov::test {

inline CameraModel cam0() {
  return loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
}

inline GrayImageView viewOf(const RenderResult& r) {
  return {r.gray.data(), r.width, r.height, r.width};
}

/// Camera pose in W at `range` from the box origin, `elevation` above its top face, azimuth.
inline Eigen::Isometry3d cameraAround(const Scene& scene, double range, double elevation_deg,
                                      double azimuth_deg) {
  const double el = elevation_deg * M_PI / 180, az = azimuth_deg * M_PI / 180;
  const Eigen::Vector3d target = scene.T_W_O.translation();
  const Eigen::Vector3d p =
      target + range * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                       std::sin(el));
  const Eigen::Vector3d z = (target - p).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = p;
  return T;
}

}  // namespace samfov::test
