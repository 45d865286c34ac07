#pragma once
// Readers for ViSP's hand-eye data files (datasets/third_party/visp-hand-eye), test-only.
#include <string>
#include <vector>

#include "samfov/core/rotation.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov::test {

inline const std::string kVispDir =
    std::string(SAMFOV_SOURCE_DIR) + "/datasets/third_party/visp-hand-eye";

/// franka_pose_rPe_i.yaml: {rows: 6, cols: 1, data: [[tx], [ty], [tz], [tux], [tuy], [tuz]]}.
inline Eigen::Isometry3d readVispPose(const std::string& file) {
  const yaml::Node root = yaml::loadFile(file);
  const yaml::Node data = root["data"];
  double v[6];
  for (int i = 0; i < 6; ++i) v[i] = data.at(i).at(0).asDouble();
  return makePose(rotationFromThetaU(Eigen::Vector3d(v[3], v[4], v[5])),
                  Eigen::Vector3d(v[0], v[1], v[2]));
}

inline Eigen::Isometry3d vispPose(const Eigen::Vector3d& t, const Eigen::Vector3d& theta_u_deg) {
  return makePose(rotationFromThetaU(theta_u_deg * M_PI / 180.0), t);
}

}  // namespace samfov::test
