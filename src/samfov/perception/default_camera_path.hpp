#pragma once
/// @file
/// Where the default camera files of the source tree are (calib/cam0.yaml, calib/cam1.yaml).

#include <string>

#include "samfov/model/urdf_loader.hpp"

namespace samfov {

/// calib/<name>.yaml of the source tree, e.g. defaultCameraPath("cam0").
inline std::string defaultCameraPath(const std::string& name) {
  return modelsDir() + "/../calib/" + name + ".yaml";
}

}  // namespace samfov
