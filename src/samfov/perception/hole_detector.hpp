#pragma once
/// @file
/// The hole in the box: its mouth is a circle of known diameter on the box's top face, seen as a
/// dark ellipse in a bright rim. With a box pose the ellipse is predicted, its edge searched for
/// along rays near the prediction and refined to sub-pixel edges; without one (tags occluded) the
/// image is searched for a dark ellipse directly and the range comes from the known diameter.
/// Which way it was found is reported.
///
/// No false holes: the mission acts on what is reported, so a wrong hole is worse than none.
///  - With a box pose (status ok) only the predicted place counts: the measured ellipse must lie
///    within a centre tolerance of the prediction (HoleDetection::center_tolerance_px: a floor,
///    plus k sigma of the predicted centre from the pose covariance, plus the pose's reprojection
///    RMS, capped), at the predicted size, and the centre is the ray's intersection with the top
///    face. The whole-image search is never used then. If the predicted rim is not seen (too
///    few rays across the predicted ellipse rise from the dark mouth to the rim by
///    min_rim_contrast near the predicted edge), or the caller's occlusion mask covers it, the
///    hole is kOccluded; a fit that fails its checks on a partly hidden rim is kOccluded too,
///    on a wholly seen one kRejectedInconsistent.
///  - Without one, a direct candidate must give a plausible range from the known diameter
///    (within [min_range_m, max_range_m] in front of the camera), must not lie on a detected tag
///    (BoxPose::detected_quads or HoleDetectorOptions::tag_quads), its edges must fit an ellipse
///    (as with a box pose), and, with an expected axis, its foreshortening must match the axis's
///    tilt to the ray. The best failing candidate is reported as kRejectedInconsistent.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "samfov/model/scene.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_model.hpp"

namespace samfov {

enum class HoleMethod { kNone, kPredictedRoi, kDirect };
const char* toString(HoleMethod method);

/// What the detector concluded (HoleDetection::reason says why in words).
enum class HoleStatus {
  kFound,                 // a hole consistent with the box pose (or, without one, plausible)
  kOccluded,              // the predicted mouth is hidden (rim not seen, or the occlusion mask)
  kNotFound,              // nothing hole-like (or the predicted hole is out of view)
  kRejectedInconsistent,  // a candidate was found but disagrees with the box pose / plausibility
};
const char* toString(HoleStatus status);

/// An image ellipse: full axis lengths, angle of the major axis from the image x axis.
struct ImageEllipse {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double major_px = 0.0;
  double minor_px = 0.0;
  double angle_rad = 0.0;
};

struct HoleDetectorOptions {
  double roi_margin_px = 12.0;     // kept for compatibility (the edge search band replaces it)
  double max_center_offset = 0.6;  // cap of the centre tolerance, of the predicted major axis
  int edge_rays = 90;              // rays for the sub-pixel edge refinement
  double min_area_px = 25.0;       // direct search: smallest blob

  // --- With a box pose: consistency with the prediction.
  /// Centre tolerance = center_floor_px + center_sigma * sigma_uv + box rms_px, capped by
  /// max_center_offset * predicted major axis and by max_center_offset_m (at the hole's range).
  /// sigma_uv: the largest standard deviation of the predicted mouth centre in the image, from
  /// the pose covariance (BoxPose::covariance) through the projection's Jacobian. The floor
  /// covers the ellipse fit's error on a partly hidden rim (measured on renders: < 1 px).
  double center_floor_px = 1.5;
  double center_sigma = 3.0;
  double max_center_offset_m = 0.006;  // the tolerance never admits more than this on the face
  /// The measured major and minor axes within this relative error of the predicted ones
  /// (plus 1 px for small ellipses; renders: within 1 %, 5 % with the rim partly hidden).
  double max_size_error = 0.1;
  /// Rim visibility: along each ray, within the centre tolerance (+1 px) of the predicted edge,
  /// the profile must rise by min_rim_contrast grey levels from the mouth's dark (the darkest
  /// inside the edge) to the rim; at least min_rim_seen_fraction of the rays must see it, else
  /// the hole is kOccluded. An ellipse fit needs min_fit_fraction of the rays to give an edge.
  double min_rim_contrast = 30.0;
  double min_rim_seen_fraction = 0.5;
  double min_fit_fraction = 0.4;
  /// The fit: at least min_inlier_fraction of the edges within 1 px of the fitted ellipse, and
  /// their RMS distance to it at most max_edge_rms_px (renders: 0.1-0.4 px).
  double min_inlier_fraction = 0.75;
  double max_edge_rms_px = 0.6;
  /// Optional occlusion hint: a mask of the image size, non-zero where the caller knows the view
  /// is blocked (e.g. the arm's projected silhouette). If more than max_masked_fraction of the
  /// predicted rim lies on it, the hole is kOccluded; masked rays are not used for the fit. A
  /// mask of another size than the image is ignored.
  GrayImageView occlusion_mask;
  double max_masked_fraction = 0.5;

  // --- Without a box pose: plausibility of the direct search.
  double min_range_m = 0.05;
  double max_range_m = 2.5;
  /// With an expected axis: |measured tilt - tilt of the expected axis to the ray| below this.
  double max_tilt_error_rad = 0.35;
  /// Quads (4 corners, image) of detected tags, in addition to BoxPose::detected_quads: a dark
  /// blob on a tag is a tag bit, never the hole.
  std::vector<std::array<Eigen::Vector2d, 4>> tag_quads;
};

struct HoleDetection {
  HoleStatus status = HoleStatus::kNotFound;
  bool found = false;  // status == kFound (kept for the callers that only need yes/no)
  HoleMethod method = HoleMethod::kNone;  // of the accepted or the rejected candidate
  std::string reason;                     // why not found / occluded / rejected (empty if found)
  ImageEllipse ellipse;                   // measured mouth ellipse (distorted image)
  ImageEllipse predicted;                 // from the box pose (kPredictedRoi only)
  double edge_rms_px = 0.0;               // RMS distance of the refined edge points to the ellipse
  Eigen::Vector3d center_C = Eigen::Vector3d::Zero();  // hole mouth centre in the camera
  Eigen::Vector3d axis_C = Eigen::Vector3d::UnitZ();   // hole axis (out of the box) in the camera
  bool axis_ambiguous = false;  // direct method without an expected axis: two-fold ambiguity
  /// With a box pose: the fraction of rays along the predicted rim that see the mouth's contrast
  /// (-1 without a prediction), and the centre tolerance that was applied.
  double rim_seen_fraction = -1.0;
  double center_tolerance_px = 0.0;
  double range_m = 0.0;  // |center_C| measured, of the rejected candidate, or predicted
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
/// With a box pose that is ok the result is consistent with it or not found (see the file
/// comment); `found` is true only for status kFound.
HoleDetection detectHole(const CameraModel& cam, const Scene& scene, const GrayImageView& image,
                         const BoxPose* box, const Eigen::Vector3d* expected_axis_C = nullptr,
                         const HoleDetectorOptions& options = {});

}  // namespace samfov
