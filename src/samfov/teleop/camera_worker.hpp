#pragma once
/// @file
/// The perception side of a teleop session: for each exposure it renders cam0 and cam1 from
/// the truth, perceives them (mission/camera_rig.hpp) into the TargetTracker, re-plans the
/// view with the FoV optimizer, and draws the operator's view. The control loop hands it
/// exposures and joint states and reads a PerceptionSnapshot back, never waiting on it: in real
/// time the worker runs on its own thread (start()), in fast mode the loop calls process().

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>

#include "samfov/control/setpoint_shaper.hpp"
#include "samfov/fov/view_objective.hpp"
#include "samfov/fov/yaw_planner.hpp"
#include "samfov/mission/camera_rig.hpp"
#include "samfov/teleop/spsc_ring.hpp"
#include "samfov/teleop/teleop_runner.hpp"

namespace samfov {
class SceneRenderer;
struct RenderResult;
}  // namespace samfov

namespace samfov::teleop {

/// What the console shows besides the images (written by the control loop at each exposure).
struct ConsoleStatus {
  const char* mission_state = "operator";
  const char* control = "operator";  // or "autonomy"
  const char* yaw_source = "fov";    // or "operator"
  const char* twist_frame = "camera";
  const char* input_status = "lost";
  bool deadman = false;
  bool fixture_active = false;
  double yaw_rad = 0.0, yaw_target_rad = 0.0;
  Eigen::Vector3d ee_W = Eigen::Vector3d::Zero();
  double ee_speed_m_s = 0.0;
  double depth_m = 0.0;
  double contact_N = 0.0;
  double worst_period_ms = 0.0;
  long late_periods = 0;
};

/// One exposure: the truth to render and what the robot believed at mid-exposure.
struct Exposure {
  double t = 0.0;
  std::int64_t t_ns = 0;
  VectorN q_true = VectorN::Zero();
  VectorN q_meas = VectorN::Zero();
  double qd0_true = 0.0;
  Eigen::Isometry3d T_W_root_true = Eigen::Isometry3d::Identity();  // the platform's tilt
  Eigen::Isometry3d tilt_belief = Eigen::Isometry3d::Identity();
  bool tilt_valid = false;
  bool operator_has_yaw = false;
  /// The operator's axes in W and the believed tool tip, for the stick arrows.
  Eigen::Matrix3d R_W_F = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_W_E = Eigen::Vector3d::Zero();
  ConsoleStatus console;
};

/// What the loop reads back.
struct PerceptionSnapshot {
  long version = 0;  // processed exposures
  TargetEstimate box, hole;
  bool fov_planned = false;  // the optimizer has a yaw target
  double fov_target_rad = 0.0;
  int fov_target_changes = 0;
  double fov_score = 0.0;
  int fov_visible = 0;
  int cam0_tags = 0;
  bool cam0_hole = false, cam1_hole = false;
  int cam1_hole_updates = 0;
};

struct WorkerCounts {
  int frames[2] = {0, 0};
  int cam0_hole_accepted = 0;
  int cam0_without_hole = 0;
  /// The same two while the true tip was above the hole's mouth (before the peg hides it).
  int cam0_above_mouth = 0;
  int cam0_without_hole_above_mouth = 0;
  int cam1_hole_accepted = 0;
  int false_holes = 0;
  int processed = 0;
  int dropped = 0;  // real time: exposures replaced before they were taken
  long joint_states_dropped = 0;
};

class CameraWorker {
 public:
  /// `truth` renders, `belief` perceives and plans; `planner_config` empty: FoV off.
  CameraWorker(const RobotModel& truth, const RobotModel& belief, const Scene& scene,
               std::vector<mission::CameraRig> rigs, std::uint64_t seed,
               std::optional<fov::FovConfig> planner_config, const ShaperGains& shaper,
               double fov_rate_hz, TeleopObserver* observer);
  ~CameraWorker();
  CameraWorker(const CameraWorker&) = delete;
  CameraWorker& operator=(const CameraWorker&) = delete;

  /// Control loop: the measured joints at t_ns (lock-free).
  void pushJointState(std::int64_t t_ns, const VectorN& q);
  /// Control loop: a copy of the latest results, or false if the worker holds them now.
  bool trySnapshot(PerceptionSnapshot* out);

  /// Fast mode: processes one exposure on the calling thread.
  void process(const Exposure& e);
  /// Real time: a thread that processes the latest submitted exposure.
  void start();
  /// Real time: replaces the waiting exposure (latest wins; never blocks for long).
  void submit(const Exposure& e);
  void stop();

  WorkerCounts counts() const;
  const std::vector<mission::CameraRig>& rigs() const { return rigs_; }

 private:
  struct JointSample {
    std::int64_t t_ns = 0;
    VectorN q = VectorN::Zero();
  };
  void run();
  void drawAndPublish(const Exposure& e, const RenderResult* images[2]);
  std::string stateJson(const Exposure& e) const;

  const RobotModel& truth_;
  const RobotModel& belief_;
  const Scene& scene_;
  std::vector<mission::CameraRig> rigs_;
  std::uint64_t seed_;
  TargetTracker tracker_;
  std::unique_ptr<fov::FovYawPlanner> planner_;
  TeleopObserver* observer_;
  std::unique_ptr<SceneRenderer> renderer_;  // made on the thread that renders (EGL context)
  std::unique_ptr<RenderResult> images_[2];
  RobotData truth_data_;
  SpscRing<JointSample, 8192> joints_;
  int exposure_index_ = 0;
  // The results, for the loop.
  mutable std::mutex snapshot_mutex_;
  PerceptionSnapshot snapshot_;
  WorkerCounts counts_;
  std::optional<fov::ViewEvaluation> last_view_;
  std::deque<std::array<double, 3>> yaw_timeline_;  // t, yaw, target (deg)
  // Real time.
  std::mutex slot_mutex_;
  std::condition_variable slot_cv_;
  std::optional<Exposure> slot_;
  bool stopping_ = false;
  std::atomic<int> dropped_{0};
  std::thread thread_;
};

}  // namespace samfov::teleop
