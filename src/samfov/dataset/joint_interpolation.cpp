#include "samfov/dataset/joint_interpolation.hpp"

#include <algorithm>

namespace samfov::dataset {

const char* toString(JointLookup status) {
  switch (status) {
    case JointLookup::kOk:
      return "ok";
    case JointLookup::kEmpty:
      return "no_joint_samples";
    case JointLookup::kOutOfRange:
      return "outside_joint_samples";
    case JointLookup::kGapTooLarge:
      return "joint_gap_too_large";
  }
  return "unknown";
}

JointLookup interpolateJoints(const std::vector<JointSample>& samples, std::int64_t t_ns,
                              JointSample* out, std::int64_t max_gap_ns) {
  if (samples.empty()) return JointLookup::kEmpty;
  if (t_ns < samples.front().timestamp_ns || t_ns > samples.back().timestamp_ns) {
    return JointLookup::kOutOfRange;
  }
  const auto upper =
      std::lower_bound(samples.begin(), samples.end(), t_ns,
                       [](const JointSample& s, std::int64_t t) { return s.timestamp_ns < t; });
  if (upper->timestamp_ns == t_ns) {
    *out = *upper;
    return JointLookup::kOk;
  }
  const auto lower = upper - 1;
  const std::int64_t gap = upper->timestamp_ns - lower->timestamp_ns;
  if (max_gap_ns >= 0 && gap > max_gap_ns) return JointLookup::kGapTooLarge;
  const double s = static_cast<double>(t_ns - lower->timestamp_ns) / static_cast<double>(gap);
  out->timestamp_ns = t_ns;
  out->q = (1.0 - s) * lower->q + s * upper->q;
  out->qd = (1.0 - s) * lower->qd + s * upper->qd;
  out->imu_roll = (1.0 - s) * lower->imu_roll + s * upper->imu_roll;
  out->imu_pitch = (1.0 - s) * lower->imu_pitch + s * upper->imu_pitch;
  return JointLookup::kOk;
}

}  // namespace samfov::dataset
