#pragma once
/// @file
/// The hole in the box: its mouth is a circle of known diameter on the box's top face, seen as a
/// dark ellipse. With a box pose the ellipse is predicted, searched for in that region of
/// interest and refined to sub-pixel edges; without one (tags occluded) the image is searched
/// for a dark ellipse directly and the range comes from the known diameter. Which way it was
/// found is reported.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "samfov/model/scene.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_model.hpp"

namespace samfov {

enum class HoleMethod { kNone, kPredictedRoi, kDirect };
const char* toString(HoleMethod method);

/// An image ellipse: full axis lengths, angle of the major axis from the image x axis.
struct ImageEllipse {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double major_px = 0.0;
  double minor_px = 0.0;
  double angle_rad = 0.0;
};

struct HoleDetectorOptions {
  double roi_margin_px = 12.0;
  double max_center_offset = 0.6;  // of the predicted major axis
  int edge_rays = 90;              // rays for the sub-pixel edge refinement
  double min_area_px = 25.0;       // direct search: smallest blob
};

struct HoleDetection {
  bool found = false;
  HoleMethod method = HoleMethod::kNone;
  ImageEllipse ellipse;      // measured mouth ellipse (distorted image)
  ImageEllipse predicted;    // from the box pose (kPredictedRoi only)
  double edge_rms_px = 0.0;  // RMS distance of the refined edge points to the ellipse
  Eigen::Vector3d center_C = Eigen::Vector3d::Zero();  // hole mouth centre in the camera
  Eigen::Vector3d axis_C = Eigen::Vector3d::UnitZ();   // hole axis (out of the box) in the camera
  bool axis_ambiguous = false;  // direct method without an expected axis: two-fold ambiguity
};

/// The hole's centre and axis carried into the world with the camera pose at the exposure
/// time (e.g. TargetTracker::cameraPoseAt, or forward kinematics and the extrinsics).
struct HoleInWorld {
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitZ();
};
HoleInWorld holeInWorld(const HoleDetection& hole, const Eigen::Isometry3d& T_W_C);

/// The mouth ellipse predicted from a box pose (distorted projection of the rim circle).
ImageEllipse predictHoleEllipse(const CameraModel& cam, const Scene& scene,
                                const Eigen::Isometry3d& T_C_O);

/// Detects the hole. `box` may be null or not ok (then the direct search runs); `expected_axis_C`
/// (may be null) resolves the direct method's axis ambiguity, e.g. the world's up axis in C.
HoleDetection detectHole(const CameraModel& cam, const Scene& scene, const GrayImageView& image,
                         const BoxPose* box, const Eigen::Vector3d* expected_axis_C = nullptr,
                         const HoleDetectorOptions& options = {});

}  // namespace samfov
