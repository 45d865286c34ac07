#pragma once
/// @file
/// Camera faults of a mission (issue 14; mission key `camera_faults`, datasets/missions/README.md):
/// what happens to a frame between the exposure and perception. The mission runner asks
/// cameraFaultAt() for each exposure; the truth's images and poses are rendered as usual.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "samfov/core/yaml_util.hpp"

namespace samfov::mission {

enum class CameraFaultKind {
  kDrop,            // the frame never arrives (a burst: a long duration)
  kLate,            // the frame arrives `value` s later than its latency (out of order if long)
  kWrongTimestamp,  // the frame's exposure time is off by `value` s
  kCorrupt,         // the image is garbage (stripes and noise)
  kExtrinsicJump,   // the camera is knocked on its mount: from at_s on it sits `translation_m`
                    // and `rotation_deg` off its calibration (the belief keeps the calibration)
};

struct CameraFault {
  CameraFaultKind kind = CameraFaultKind::kDrop;
  int camera = -1;  // 0, 1, or -1 for both
  double at_s = 0.0;
  double duration_s = 0.0;  // 0: the one exposure at or after at_s; kExtrinsicJump: permanent
  double value = 0.0;       // kLate: extra delay, s; kWrongTimestamp: offset, s
  double translation_m = 0.0;
  double rotation_deg = 0.0;
};

/// What the faults do to one exposure.
struct CameraFaultEffect {
  bool drop = false;
  double extra_latency_s = 0.0;
  double timestamp_offset_s = 0.0;
  bool corrupt = false;
  Eigen::Isometry3d T_C_Cfault = Eigen::Isometry3d::Identity();  // the truth's extra mount error
  bool any() const;
};

/// Stable names (drop, late, wrong_timestamp, corrupt, extrinsic_jump).
const char* toString(CameraFaultKind kind);

/// Parses the `camera_faults` list. Throws samfov::Error naming the entry and the key.
std::vector<CameraFault> parseCameraFaults(const yaml::Node& list);

/// The combined effect on camera `camera` exposed at `t` (s); `period_s` is the camera period, so
/// that a fault without a duration hits exactly one exposure.
CameraFaultEffect cameraFaultAt(const std::vector<CameraFault>& faults, int camera, double t,
                                double period_s);

/// Overwrites a grey image with a corrupt one (stripes, a block of zeros, noise), seeded.
void corruptImage(std::uint8_t* gray, int width, int height, std::uint64_t seed);

}  // namespace samfov::mission
