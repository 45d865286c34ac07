#pragma once
/// @file
/// The autonomous peg-in-hole task as a state machine over what the robot believes: the tool-tip
/// pose from its own kinematics, the tracker's box and hole estimates, and the axial contact
/// force its impedance implies. It never sees the simulator's truth. Every transition is
/// recorded with its reason. One update() per control period; it writes task 1's reference and
/// says what the base yaw should do.
///
///   search -> observe -> fov_adjust -> approach -> align -> insert -> verify -> retract -> done
///
/// Failures: a target lost in approach/align holds the tool and waits (the FoV optimizer keeps
/// re-planning the view) for lost_timeout_s, then resumes or fails; a jam in insert (no depth
/// progress for jam_timeout_s, or the rim search exhausted) backs off to align, re-estimates
/// and retries at most max_retries times; the global timeout holds the tool where it is and fails.

#include <string>
#include <vector>

#include "samfov/control/task_references.hpp"
#include "samfov/mission/ee_trajectory.hpp"
#include "samfov/mission/mission_spec.hpp"
#include "samfov/perception/target_tracker.hpp"

namespace samfov::mission {

enum class MissionState {
  kSearch,
  kObserve,
  kFovAdjust,
  kApproach,
  kAlign,
  kInsert,
  kVerify,
  kRetract,
  kDone,
  kFailed,
};
constexpr int kMissionStateCount = 10;
const char* toString(MissionState state);

struct MissionEvent {
  double t = 0.0;
  MissionState from = MissionState::kSearch;
  MissionState to = MissionState::kSearch;
  std::string reason;
};

/// The robot's belief at one control period.
struct MissionInputs {
  double t = 0.0;
  Eigen::Isometry3d T_W_E = Eigen::Isometry3d::Identity();  // believed tool-tip pose
  TargetEstimate box;
  TargetEstimate hole;
  /// Accepted hole measurements from cam1 since the mission started (align waits for new ones).
  int cam1_hole_updates = 0;
  /// The yaw is at the FoV target and at rest (or the FoV is off).
  bool yaw_settled = false;
  /// The FoV optimizer has planned at least once on the current estimates (or is off).
  bool fov_planned = false;
};

class PegInHoleTask {
 public:
  /// `K_axial_N_m`: the impedance's translational stiffness along the tool axis (the axial force
  /// estimate is K times the reference's lead over the tip). The hole's depth and diameter
  /// come from the scene's layout; T_W_E0 is the believed start pose, held in `search`.
  PegInHoleTask(const MissionSpec& spec, double K_axial_N_m, double hole_depth_m,
                double hole_diameter_m, const Eigen::Isometry3d& T_W_E0);

  /// Advances the task by one period and writes task 1's references (pose, twist, contact).
  void update(const MissionInputs& in, TaskReferences& references);

  MissionState state() const { return state_; }
  bool finished() const { return state_ == MissionState::kDone || state_ == MissionState::kFailed; }
  bool succeeded() const { return succeeded_; }
  const std::string& failureReason() const { return failure_reason_; }
  const std::vector<MissionEvent>& events() const { return events_; }
  /// First time each state was entered (negative: never).
  double enteredAt(MissionState s) const { return entered_at_[static_cast<int>(s)]; }
  /// Believed insertion depth of the tip below the hole estimate's mouth, m (along -z_H).
  double believedDepth() const { return depth_; }
  /// Axial force the impedance applies (K times the reference's lead), N.
  double axialForceEstimate() const { return axial_force_; }
  int retries() const { return retries_; }
  bool searching() const { return search_active_; }
  /// The hole frame the insertion uses (frozen at the start of insert).
  const Eigen::Isometry3d& insertionFrame() const { return T_W_H_; }

 private:
  void enter(MissionState next, double t, const std::string& reason);
  void fail(double t, const std::string& reason);
  /// Tool-tip pose `height` above the hole estimate's mouth, peg along -z_H, keeping the
  /// current rotation about the axis as far as possible; plus a lateral offset in H's xy.
  Eigen::Isometry3d poseAboveHole(double height, const Eigen::Vector2d& offset_H) const;
  void moveTo(const Eigen::Isometry3d& target, double speed, double t);
  bool moveDone(double t) const { return t >= move_end_s_; }
  void holdHere(double t);
  /// The hole estimate's position with the box's top-face normal as its axis (when tracked).
  Eigen::Isometry3d holeFrame(const MissionInputs& in) const;

  MissionSpec spec_;
  double K_axial_;
  double hole_depth_;
  double hole_radius_;
  MissionState state_ = MissionState::kSearch;
  double state_start_ = 0.0;
  std::vector<MissionEvent> events_;
  double entered_at_[kMissionStateCount];
  bool succeeded_ = false;
  std::string failure_reason_;

  EeTrajectory path_;
  Eigen::Isometry3d T_W_Ed_ = Eigen::Isometry3d::Identity();  // the reference in force
  double move_end_s_ = 0.0;
  Eigen::Isometry3d T_W_H_ = Eigen::Isometry3d::Identity();  // hole estimate used for motion
  Eigen::Isometry3d T_W_E_ = Eigen::Isometry3d::Identity();  // last believed tool pose

  // observe / align bookkeeping
  int cam1_updates_at_align_ = 0;
  double align_confirmed_since_ = -1.0;
  bool descended_ = false;  // align: the final descent to align_height_m has begun
  bool cam1_confirmed_ = false;
  bool backing_off_ = false;  // align after a failed insert: the back-off move is under way
  double lost_since_ = -1.0;

  // insert
  double depth_ = 0.0;
  double ref_depth_ = 0.0;
  double axial_force_ = 0.0;
  double best_depth_ = 0.0;
  double progress_at_ = 0.0;
  bool landed_ = false;        // the peg stalled on the surface in this insert attempt
  double landed_depth_ = 0.0;  // believed depth where it did
  // The rim search: probe points in H's xy, the one under way and its phase.
  enum class ProbePhase { kLift, kMove, kDescend };
  bool search_active_ = false;
  std::vector<Eigen::Vector2d> probes_;
  std::size_t probe_ = 0;
  ProbePhase probe_phase_ = ProbePhase::kLift;
  double probe_phase_start_ = 0.0;
  double probe_best_ = 0.0;         // deepest believed depth in this probe's descent
  double probe_progress_at_ = 0.0;  // ... and when it was reached
  Eigen::Vector2d lateral_offset_ = Eigen::Vector2d::Zero();
  int retries_ = 0;
};

}  // namespace samfov::mission
