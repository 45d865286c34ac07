#pragma once
/// @file
/// Where the default camera files are (calib/cam0.yaml, calib/cam1.yaml of the data folder).

#include <string>

#include "samfov/core/resources.hpp"

namespace samfov {

/// calib/<name>.yaml of samfov's data folder, e.g. defaultCameraPath("cam0").
inline std::string defaultCameraPath(const std::string& name) {
  return dataPath("calib/" + name + ".yaml");
}

}  // namespace samfov
