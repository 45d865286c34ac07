#pragma once
/// @file
/// World-frame tracking of the box and the hole from cam0 (platform) and cam1 (flange). Each
/// camera frame carries its exposure timestamp; the tracker interpolates the joint states at that
/// time (frames arrive after the sensor latency, when newer joint states are already buffered),
/// carries the camera measurement into W through forward kinematics and the camera extrinsics,
/// gates it against the current estimate (outlier rejection), and fuses it in a per-target
/// Kalman filter (random-walk position; the box orientation, and the hole axis, blended with the
/// same gain and gated with orientation_gate_rad). Each target has a confidence, and is lost
/// after a timeout without an accepted measurement.
///
/// Each camera keeps its own track of each target, and box()/hole() fuse them. Why: a camera's
/// extrinsic calibration error is shared by all its measurements, so averaging many frames of a
/// far camera never removes it; the per-camera tracks are weighted by their covariance plus this
/// systematic part (extrinsic_*_std, the rotation part growing with the range), so cam1's close
/// view of the hole dominates cam0's view from 2 m once cam1 sees it. A camera's first
/// measurement is gated against the other cameras' estimate (widened by the systematic part),
/// and a track that restarts elsewhere (the target moved) drops the tracks that disagree. A
/// camera's track that timed out still counts, its covariance grown by the random walk over its
/// age (cam1 stops seeing the mouth once the peg is over it; the hole has not moved).
///
/// The hole is gated against the box (the same camera's box track when it has one, so that the
/// calibration error cancels; otherwise the fused box with the systematic part): while it is
/// tracked and the hole's place in the box is known (TargetTrackerOptions::T_O_H, set by the
/// constructor that takes the Scene), a hole measurement farther than hole_box_gate_m (plus 3 sigma
/// of the box position) from T_W_O * T_O_H, or whose axis is off the box's by more than
/// orientation_gate_rad, is inconsistent: it is neither fused nor allowed to (re)initialise the
/// hole track, and is counted in TargetEstimate::rejected_inconsistent. A hole track that itself
/// disagrees with the tracked box (e.g. started before the box was seen) is dropped (kLost).
///
/// A broken calibration (a knock on a camera's mount) makes that camera self-consistent but
/// wrong: its box and hole move together, so the hole-on-box gate cannot see it, and its track
/// simply restarts at the wrong place. Two cameras can: when a camera's measurements of a target
/// disagree with another camera's track in time, beyond both covariances and both systematic
/// parts, frame after frame by about the same offset, while the other camera goes on seeing,
/// one of the two calibrations broke. The suspect is the camera whose view of the target moved
/// since the two last agreed (a knock moves a static target in that camera's view only); else
/// the one whose own track jumped (re-initialised after outliers) since; else the one whose
/// systematic error at its range is the larger (the same mount error moves its world estimate
/// farther: 2 deg is 70 mm at 2 m, 7 mm at 0.2 m). Its tracks are dropped, it is never fused
/// again (kRejectedCalibration), and calibrationFaults() says why.

#include <algorithm>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "samfov/core/types.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_model.hpp"
#include "samfov/perception/hole_detector.hpp"

namespace samfov {

struct TargetTrackerOptions {
  double position_gate_m = 0.03;      // a measurement farther than this from the estimate ...
  double orientation_gate_rad = 0.1;  // ... or rotated more is an outlier
  int reinit_after_outliers = 5;      // consecutive outliers that restart the track (target moved)
  double process_noise_m2_per_s = 1e-6;  // random-walk variance rate of the target position
  double min_measurement_std_m = 0.0005;
  double default_measurement_std_m = 0.003;  // when a measurement has no covariance (hole)
  double lost_timeout_s = 1.0;
  double confidence_time_constant_s = 0.5;
  double max_joint_gap_s = 0.05;  // joint samples around the exposure must be this close
  std::size_t joint_buffer_size = 4000;
  /// The hole frame in the box frame (Scene::T_O_H()); unset: the hole is not gated on the box.
  std::optional<Eigen::Isometry3d> T_O_H;
  /// Hole vs T_W_O * T_O_H, plus 3 sigma of the box position: the default keeps every fused
  /// hole within 1 cm of where the tracked box puts it.
  double hole_box_gate_m = 0.008;
  /// Standard deviations of each camera's extrinsic calibration error (unknown to the tracker,
  /// assumed isotropic): a measurement at range r carries sqrt(t^2 + (r * rot)^2) per axis that
  /// averaging does not remove.
  double extrinsic_rotation_std_rad = 0.2 * 3.14159265358979 / 180.0;
  double extrinsic_translation_std_m = 0.002;
  /// A measurement disagrees with another camera's track when farther from it than this plus
  /// 3 sigma of both covariances and both cameras' systematic parts; calibration_frames such
  /// frames in a row, each within this plus 3 sigma of the measurement of their mean offset,
  /// break a calibration, if the other camera went on updating its track meanwhile (more frames
  /// than reinit_after_outliers: a target that really moved is re-acquired by both cameras
  /// first, or seen by one only). 0 frames: never checked.
  double calibration_gate_m = 0.008;
  int calibration_frames = 10;
  /// Without a move or a jump to tell, the suspect is named only if its systematic standard
  /// deviation is this many times the other camera's; below, the disagreement is reported without a
  /// suspect and nothing changes.
  double calibration_suspect_ratio = 2.0;
};

enum class TargetStatus { kUnknown, kTracking, kLost };
const char* toString(TargetStatus status);

enum class FrameResult {
  kAccepted,
  kRejectedOutlier,
  kReinitialised,
  kNoMeasurement,         // nothing usable in the frame
  kNoJointState,          // the exposure time is outside the joint buffer (or a gap in it)
  kRejectedInconsistent,  // hole only: disagrees with the tracked box (never fused or (re)init)
  kRejectedCalibration,   // the camera's calibration was judged broken: never fused again
};
const char* toString(FrameResult result);

struct TargetEstimate {
  TargetStatus status = TargetStatus::kUnknown;
  Eigen::Isometry3d T_W = Eigen::Isometry3d::Identity();  // T_W_O (box) or T_W_H (hole)
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();
  double confidence = 0.0;  // 0..1
  std::int64_t last_update_ns = 0;
  int accepted = 0;
  int rejected = 0;
  int consecutive_outliers = 0;
  int rejected_inconsistent = 0;  // hole: measurements inconsistent with the tracked box
};

/// Two cameras' views of one target that disagreed persistently (TargetTracker's file comment).
struct CalibrationFault {
  int suspect = -1;      // the camera judged broken; -1: neither could be named (nothing changed)
  int measured_by = -1;  // the camera whose measurements disagreed ...
  int track_of = -1;     // ... with this camera's track
  bool hole = false;     // the target it was seen on (else the box)
  double disagreement_m = 0.0;  // mean distance between the two cameras' positions of it
  std::int64_t detected_ns = 0;
};

/// One processed camera frame.
struct CameraFrame {
  int camera_index = 0;          // index into the cameras given to the tracker
  std::int64_t exposure_ns = 0;  // mid-exposure time
  BoxPose box;                   // may have status kNoTags
  HoleDetection hole;            // may be not found
};

class TargetTracker {
 public:
  /// `cameras[i].mount_frame` ("platform" | "lwr_flange") picks the robot frame they ride on.
  TargetTracker(const RobotModel& model, std::vector<CameraModel> cameras,
                const TargetTrackerOptions& options = {});
  /// The same, with the hole gated on the box: options.T_O_H = scene.T_O_H() unless already set.
  TargetTracker(const RobotModel& model, std::vector<CameraModel> cameras, const Scene& scene,
                TargetTrackerOptions options = {});

  /// Buffers a joint state; timestamps must increase.
  void addJointState(std::int64_t t_ns, const VectorN& q);
  /// Joint angles at time t by linear interpolation; false outside the buffer or across a gap.
  bool jointStateAt(std::int64_t t_ns, VectorN* q) const;
  /// Pose of camera i in W at time t.
  bool cameraPoseAt(int camera_index, std::int64_t t_ns, Eigen::Isometry3d* T_W_C);

  /// Fuses a frame; returns what happened to the box and to the hole measurement.
  std::pair<FrameResult, FrameResult> addFrame(const CameraFrame& frame);

  /// Estimates at time `now_ns` (confidence decays, status turns kLost after the timeout). The
  /// hole's T_W has the hole axis as z; its x axis is arbitrary (kept from the first measurement).
  /// position_covariance includes the cameras' systematic part. Counts are summed over cameras.
  TargetEstimate box(std::int64_t now_ns) const;
  TargetEstimate hole(std::int64_t now_ns) const;
  /// One camera's own track (its covariance without the systematic part).
  TargetEstimate box(std::int64_t now_ns, int camera_index) const;
  TargetEstimate hole(std::int64_t now_ns, int camera_index) const;

  /// The broken calibrations found so far, in order (and unresolved disagreements, suspect -1).
  const std::vector<CalibrationFault>& calibrationFaults() const { return calibration_faults_; }
  /// Whether camera i's calibration was judged broken (its frames are no longer fused).
  bool calibrationBroken(int camera_index) const;

 private:
  /// What a measurement tells about the target's orientation: nothing, all of it (box), or only
  /// the direction of its z axis (hole).
  enum class MeasuredOrientation { kNone, kFull, kAxis };
  /// One camera's track of one target, and the range of its last measurement.
  struct Track {
    TargetEstimate estimate;
    double range_m = 0.0;
    std::int64_t jumped_ns = -1;  // the last re-initialisation of a running track (-1: none)
  };
  using Tracks = std::vector<Track>;  // one per camera
  /// Fuses a measurement from camera `c` at `range_m` into tracks[c]; a fresh track is gated
  /// against the other cameras' fused estimate.
  FrameResult fuse(Tracks& tracks, int c, const Eigen::Isometry3d& T_W_measured,
                   const Eigen::Matrix3d& R_W, double range_m, std::int64_t t_ns,
                   MeasuredOrientation orientation);
  TargetEstimate at(const TargetEstimate& target, std::int64_t now_ns) const;
  /// The tracks fused (inverse covariance weights, systematic part included), without camera
  /// `exclude`. The orientation is the best-weighted track's.
  TargetEstimate fused(const Tracks& tracks, std::int64_t now_ns, int exclude = -1) const;
  /// Variance per axis of a camera's systematic error at range r.
  double systematicVariance(double range_m) const;
  /// Whether a hole pose in W seen by camera `c` at `range_m` agrees with the box tracked at t
  /// (true if the box is not tracked or T_O_H is unknown). `check_axis`: also the axis.
  bool holeAgreesWithBox(const Eigen::Isometry3d& T_W_H, int c, double range_m, bool check_axis,
                         std::int64_t t_ns) const;

  /// Consecutive disagreeing measurements of one camera (c) against another camera's track (j),
  /// and where the two put the target when they last agreed.
  struct Disagreement {
    int frames = 0;
    Eigen::Vector3d p_sum = Eigen::Vector3d::Zero();    // c's measurements over `frames`
    Eigen::Vector3d ref_sum = Eigen::Vector3d::Zero();  // j's track at those times
    std::int64_t first_ns = 0;                          // the first of them
    std::int64_t last_ns = 0;
    bool agreed = false;  // the two agreed at agreed_ns, c at p_agreed and j at ref_agreed
    std::int64_t agreed_ns = 0;
    Eigen::Vector3d p_agreed = Eigen::Vector3d::Zero();
    Eigen::Vector3d ref_agreed = Eigen::Vector3d::Zero();
    bool reported = false;  // an unresolved disagreement is reported once

    Eigen::Vector3d offsetMean() const { return (p_sum - ref_sum) / std::max(1, frames); }
    void restart() {
      frames = 0;
      p_sum.setZero();
      ref_sum.setZero();
    }
  };
  /// Compares camera c's measurement of the box or the hole at p_W with the other cameras' tracks
  /// in time; when it completes the evidence of a broken calibration, drops the suspect's tracks
  /// and returns it (else -1).
  int checkCalibration(bool hole, int c, const Eigen::Vector3d& p_W, const Eigen::Matrix3d& R_W,
                       double range_m, std::int64_t t_ns);

  const RobotModel& model_;
  RobotData data_;
  std::vector<CameraModel> cameras_;
  TargetTrackerOptions options_;
  std::deque<std::pair<std::int64_t, VectorN>> joints_;
  Tracks box_;
  Tracks hole_;
  std::vector<Disagreement> disagreements_;  // [(hole * n + measured_by) * n + track_of]
  std::vector<bool> broken_;                 // per camera
  std::vector<CalibrationFault> calibration_faults_;
};

}  // namespace samfov
