#pragma once
/// @file
/// Closest points of two line segments, in closed form (the clamped minimiser of
/// |p(s) - q(t)|^2 over s, t in [0, 1]; Ericson, Real-Time Collision Detection, 5.1.9). The FoV
/// objective's smooth clearance is the distance from a line of sight to a capsule's axis minus
/// the capsule's radius: negative when the sight line passes through the capsule, and
/// continuous in the pose, unlike a ray hit. Allocation-free, never throws.

#include <Eigen/Core>

namespace samfov::fov {

struct SegmentClosestPoints {
  double distance = 0.0;  // |p - q|
  double s = 0.0;         // p = p0 + s (p1 - p0), s in [0, 1]
  double t = 0.0;         // q = q0 + t (q1 - q0), t in [0, 1]
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
};

/// Closest points of segments [p0, p1] and [q0, q1]. Degenerate (zero-length) segments are
/// points. Where the closest pair is not unique (parallel segments), one of them.
SegmentClosestPoints closestPointsOfSegments(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                             const Eigen::Vector3d& q0,
                                             const Eigen::Vector3d& q1) noexcept;

/// Clearance of segment [a, b] from a capsule of axis [c0, c1] and radius r: the segments'
/// distance minus r (in [-r, inf); < 0 iff the segment enters the capsule).
inline double capsuleClearance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c0, const Eigen::Vector3d& c1,
                               double radius) noexcept {
  return closestPointsOfSegments(a, b, c0, c1).distance - radius;
}

}  // namespace samfov::fov
