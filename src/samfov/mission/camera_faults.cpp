#include "samfov/mission/camera_faults.hpp"

#include <cmath>
#include <random>
#include <string>

#include "samfov/core/error.hpp"

namespace samfov::mission {

bool CameraFaultEffect::any() const {
  return drop || extra_latency_s != 0.0 || timestamp_offset_s != 0.0 || corrupt ||
         !T_C_Cfault.isApprox(Eigen::Isometry3d::Identity());
}

const char* toString(CameraFaultKind kind) {
  switch (kind) {
    case CameraFaultKind::kDrop:
      return "drop";
    case CameraFaultKind::kLate:
      return "late";
    case CameraFaultKind::kWrongTimestamp:
      return "wrong_timestamp";
    case CameraFaultKind::kCorrupt:
      return "corrupt";
    case CameraFaultKind::kExtrinsicJump:
      return "extrinsic_jump";
  }
  return "unknown";
}

std::vector<CameraFault> parseCameraFaults(const yaml::Node& list) {
  if (!list.isSequence()) list.fail("expected a list of camera faults");
  std::vector<CameraFault> faults;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const yaml::Node f = list.at(i);
    f.requireOnlyKeys(
        {"type", "camera", "at_s", "duration_s", "value_s", "translation_m", "rotation_deg"});
    CameraFault fault;
    const std::string type = f["type"].asString();
    bool known = false;
    for (CameraFaultKind k :
         {CameraFaultKind::kDrop, CameraFaultKind::kLate, CameraFaultKind::kWrongTimestamp,
          CameraFaultKind::kCorrupt, CameraFaultKind::kExtrinsicJump}) {
      if (type == toString(k)) {
        fault.kind = k;
        known = true;
      }
    }
    if (!known) {
      f["type"].fail("expected drop, late, wrong_timestamp, corrupt or extrinsic_jump, got '" +
                     type + "'");
    }
    if (f.has("camera")) {
      const std::string cam = f["camera"].asString();
      if (cam == "cam0") {
        fault.camera = 0;
      } else if (cam == "cam1") {
        fault.camera = 1;
      } else if (cam != "both") {
        f["camera"].fail("expected cam0, cam1 or both, got '" + cam + "'");
      }
    }
    auto nonNegative = [&](const char* key) {
      if (!f.has(key)) return 0.0;
      const double v = f[key].asDouble();
      if (v < 0.0) f[key].fail("expected a number >= 0");
      return v;
    };
    fault.at_s = nonNegative("at_s");
    fault.duration_s = nonNegative("duration_s");
    const bool timed =
        fault.kind == CameraFaultKind::kLate || fault.kind == CameraFaultKind::kWrongTimestamp;
    if (timed) {
      if (!f.has("value_s")) f.fail("missing value_s (the delay or the timestamp offset, s)");
      fault.value = f["value_s"].asDouble();
      if (fault.kind == CameraFaultKind::kLate && fault.value < 0.0) {
        f["value_s"].fail("expected a delay >= 0");
      }
    } else if (f.has("value_s")) {
      f["value_s"].fail("not used by a " + type + " fault");
    }
    if (fault.kind == CameraFaultKind::kExtrinsicJump) {
      fault.translation_m = nonNegative("translation_m");
      fault.rotation_deg = nonNegative("rotation_deg");
    } else if (f.has("translation_m") || f.has("rotation_deg")) {
      f.fail("translation_m and rotation_deg are for extrinsic_jump only");
    }
    faults.push_back(fault);
  }
  return faults;
}

CameraFaultEffect cameraFaultAt(const std::vector<CameraFault>& faults, int camera, double t,
                                double period_s) {
  CameraFaultEffect e;
  const double eps = 1e-9;
  for (const CameraFault& f : faults) {
    if (f.camera >= 0 && f.camera != camera) continue;
    if (f.kind == CameraFaultKind::kExtrinsicJump) {
      if (t + eps < f.at_s) continue;
      // A fixed direction per fault: the translation along the camera's x, the rotation about
      // an axis between x and y (what a knock on the mount does is not known in advance).
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = Eigen::Vector3d(f.translation_m, 0.0, 0.0);
      T.linear() = Eigen::AngleAxisd(f.rotation_deg * M_PI / 180.0,
                                     Eigen::Vector3d(1.0, 1.0, 0.0).normalized())
                       .toRotationMatrix();
      e.T_C_Cfault = e.T_C_Cfault * T;
      continue;
    }
    const double length = f.duration_s > 0.0 ? f.duration_s : period_s;
    if (t + eps < f.at_s || t + eps >= f.at_s + length) continue;
    switch (f.kind) {
      case CameraFaultKind::kDrop:
        e.drop = true;
        break;
      case CameraFaultKind::kLate:
        e.extra_latency_s += f.value;
        break;
      case CameraFaultKind::kWrongTimestamp:
        e.timestamp_offset_s += f.value;
        break;
      case CameraFaultKind::kCorrupt:
        e.corrupt = true;
        break;
      default:
        break;
    }
  }
  return e;
}

void corruptImage(std::uint8_t* gray, int width, int height, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> value(0, 255);
  for (int y = 0; y < height; ++y) {
    std::uint8_t* row = gray + static_cast<std::size_t>(y) * static_cast<std::size_t>(width);
    const bool zeros = y > height / 3 && y < height / 2;  // a lost block of the transfer
    for (int x = 0; x < width; ++x) {
      row[x] = zeros ? 0 : ((x / 16 + y / 16) % 2 ? static_cast<std::uint8_t>(value(rng)) : row[x]);
    }
  }
}

}  // namespace samfov::mission
