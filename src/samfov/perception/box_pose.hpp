#pragma once
/// @file
/// Pose of the box O from every visible corner of its tags in one PnP (scene.hpp gives the tag
/// corners in O), refined with Ceres under a Huber loss on the distorted reprojection, with the
/// 6x6 covariance and the reprojection RMS. Tags the pose predicts in view but that were not
/// detected are reported as occluded, so a partly hidden box is flagged rather than trusted.

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "samfov/model/scene.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/camera_model.hpp"

namespace samfov {

enum class BoxPoseStatus {
  kOk,            // pose from >= 1 tag, RMS below the limit
  kNoTags,        // none of the scene's tags detected (occluded or out of view)
  kInconsistent,  // the tags disagree: RMS above the limit even after dropping outlier tags
};
const char* toString(BoxPoseStatus status);

struct BoxPoseOptions {
  double huber_px = 1.0;        // Huber loss threshold of the Ceres refinement
  double max_rms_px = 2.0;      // above this the estimate is kInconsistent
  double outlier_tag_px = 3.0;  // a tag whose corner RMS exceeds this is dropped and re-solved
  int max_iterations = 50;
  bool compute_covariance = true;
};

struct BoxPose {
  BoxPoseStatus status = BoxPoseStatus::kNoTags;
  Eigen::Isometry3d T_C_O = Eigen::Isometry3d::Identity();
  double rms_px = 0.0;
  int num_points = 0;
  std::vector<int> used_tags;      // ids whose corners entered the fit
  std::vector<int> rejected_tags;  // detected scene tags dropped as outliers
  std::vector<int> occluded_tags;  // scene tags that face the camera inside the image, not detected
  /// Corners of every detection given (scene tag or not, used or not): image regions that are
  /// tags, where the hole detector's direct search may not report a hole.
  std::vector<std::array<Eigen::Vector2d, 4>> detected_quads;
  /// Covariance of the pose error [rotation (rad, in C); translation (m)], from Ceres at the
  /// optimum, scaled by the residual variance. Zero if not computed.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();

  bool ok() const { return status == BoxPoseStatus::kOk; }
};

/// Multi-tag box pose. Detections whose id is not a scene tag are ignored.
BoxPose estimateBoxPose(const CameraModel& cam, const Scene& scene,
                        const std::vector<TagDetection>& detections,
                        const BoxPoseOptions& options = {});

/// Scene tags whose four corners project inside the image at T_C_O and whose face points to the
/// camera (the detector could see them if nothing were in the way).
std::vector<int> tagsExpectedInView(const CameraModel& cam, const Scene& scene,
                                    const Eigen::Isometry3d& T_C_O);

}  // namespace samfov
