#pragma once
/// @file
/// Joint states at an image's timestamp: linear interpolation between the two samples around
/// it, as TargetTracker::jointStateAt does in the closed loop (an exact hit returns the sample;
/// no extrapolation; no interpolation across a gap longer than the limit).

#include <cstdint>
#include <vector>

#include "samfov/dataset/dataset_types.hpp"

namespace samfov::dataset {

/// The tracker's default gap limit (TargetTrackerOptions::max_joint_gap_s, 50 ms).
inline constexpr std::int64_t kDefaultMaxJointGapNs = 50000000;

enum class JointLookup {
  kOk,
  kEmpty,        // no joint samples
  kOutOfRange,   // before the first or after the last sample
  kGapTooLarge,  // the samples around t are more than max_gap_ns apart
};
const char* toString(JointLookup status);

/// The sample at `t_ns` (q, qd and the IMU columns interpolated alike; timestamp_ns = t_ns) in
/// `*out` when kOk. `samples` must be sorted by timestamp (loadDataset's are). A negative
/// `max_gap_ns` means no limit.
JointLookup interpolateJoints(const std::vector<JointSample>& samples, std::int64_t t_ns,
                              JointSample* out, std::int64_t max_gap_ns = kDefaultMaxJointGapNs);

}  // namespace samfov::dataset
