#pragma once
/// @file
/// The cameras of a closed loop as the simulation (truth) and the robot (belief) see them, and
/// what the robot does with one delivered frame: tags, box pose, hole, and the fusion into the
/// world-frame TargetTracker. Shared by `samfov run` (mission_runner) and `samfov teleop`.

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "samfov/mission/mission_spec.hpp"
#include "samfov/model/robot_model.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_model.hpp"
#include "samfov/perception/hole_detector.hpp"
#include "samfov/perception/target_tracker.hpp"
#include "samfov/perception/tracked_detector.hpp"

namespace samfov::mission {

/// One camera as the simulation (truth) and the robot (belief) see it.
struct CameraRig {
  std::string name;
  CameraModel truth;
  CameraModel belief;  // the calibration the estimator uses (with the unknown error)
  CameraSensorSpec spec;
  std::unique_ptr<TrackedTagDetector> detector;
  // The last perceived frame, for the log, the video and the operator's view.
  std::vector<TagDetection> tags;
  BoxPose box;
  HoleDetection hole;
  bool hole_false = false;
};

/// cam0 and cam1 of a mission: the camera files (with extrinsics, else samfov::Error), the
/// believed extrinsics perturbed by calibration_error (drawn from the mission's seed), and a
/// tracked tag detector with the believed lens per camera.
std::vector<CameraRig> makeCameraRigs(const MissionSpec& mission, const RobotModel& truth,
                                      const Scene& scene);

/// What the tracker said to one frame.
struct FrameFusion {
  bool fused = false;
  std::pair<FrameResult, FrameResult> results{FrameResult::kAccepted, FrameResult::kAccepted};
  bool hole_accepted = false;
};

/// Perceives one delivered frame into `rig` (tags, box, hole) and, when `fuse`, adds it to the
/// tracker. `tilt_belief` is the IMU's platform tilt at the exposure (identity without an
/// IMU): the tracker's kinematics is the arm's, so the measurement is turned by the tilt.
FrameFusion perceiveFrame(CameraRig& rig, int camera_index, const Scene& scene,
                          TargetTracker& tracker, const GrayImageView& image,
                          std::int64_t exposure_ns, const Eigen::Isometry3d& tilt_belief,
                          bool tilt_valid, bool fuse);

/// Image outlines for drawing: an ellipse's points, and a hole estimate's rim projected into a
/// camera at T_W_C.
std::vector<Eigen::Vector2d> ellipsePoints(const ImageEllipse& e);
std::vector<Eigen::Vector2d> projectedRim(const CameraModel& cam, const Eigen::Isometry3d& T_W_C,
                                          const Eigen::Isometry3d& T_W_H, double diameter);

}  // namespace samfov::mission
