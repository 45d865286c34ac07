#pragma once
// Shared helpers of the FoV tests: the default robot, cam0, scene and start configuration.
#include <cmath>
#include <string>

#include "samfov/fov/fov_config.hpp"
#include "samfov/model/robot_model.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"

namespace samfov::test {

inline const RobotModel& samModel() {
  static const RobotModel model = loadUrdf(std::string(SAMFOV_SOURCE_DIR) + "/models/sam.urdf");
  return model;
}
inline CameraModel cam0() {
  return loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
}
inline Scene defaultScene() {
  return loadScene(std::string(SAMFOV_SOURCE_DIR) + "/models/scene.yaml");
}
inline fov::FovConfig defaultFovConfig() {
  return fov::loadFovConfig(std::string(SAMFOV_SOURCE_DIR) + "/models/fov/default.yaml");
}
inline double deg(double d) { return d * M_PI / 180.0; }
/// The default start configuration (datasets/scenarios): peg vertical, 7 cm above the hole.
inline VectorN startQ() {
  VectorN q;
  q << 0, 0, -16.2, 0, 68.3, 0, 84.5, 0;
  return q * M_PI / 180.0;
}

}  // namespace samfov::test
