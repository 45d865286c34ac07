#pragma once
/// @file
/// `samfov teleop`: shared-control teleoperation on the simulator. The operator drives the tool
/// (task 1's reference from the stick's twist, ToolReference's limits, the virtual fixture),
/// the FoV optimizer drives the base yaw (task 2) unless the operator takes it, and the
/// autonomy button hands the insertion to PegInHoleTask and back. Perception and the FoV
/// optimizer run on the robot's belief, as in `samfov run`.
///
/// Two clocks:
///   real time  the control loop (simulator, input, shared control, controller) runs at 1 kHz
///              against the wall clock on the calling thread; the cameras (render, perceive,
///              plan the view, draw the operator's view) run on a second thread on the latest
///              exposure, so a slow frame never delays a control period. The loop hands the
///              camera thread the exposures and joint states through a lock-free ring and a
///              latest-wins slot, and reads its results with try_lock (never waits).
///   fast       the same steps on simulated time, single-threaded and deterministic for a seed
///              and an input script: frames are processed at their latency, as in `samfov run`.
///              Tests and campaigns use it.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "samfov/mission/mission_spec.hpp"
#include "samfov/operator_input/operator_input.hpp"
#include "samfov/teleop/teleop_config.hpp"

namespace samfov::teleop {

/// The operator's view (the web page). Called from the camera thread.
class TeleopObserver {
 public:
  virtual ~TeleopObserver() = default;
  /// A JPEG of camera 0 (cam0) or 1 (cam1) with the overlays drawn.
  virtual void onFrame(int camera, std::vector<std::uint8_t> jpeg) = 0;
  /// The console's state as JSON (schema: README "Teleoperation").
  virtual void onState(std::string json) = 0;
};

struct TeleopRunOptions {
  std::string out_dir;  // log.csv, events.jsonl, summary.json; empty: nothing written
  std::string urdf_path;
  std::string gains_path;
  TeleopConfig config;
  InputSource* input = nullptr;        // required
  TeleopObserver* observer = nullptr;  // optional
  bool realtime = true;
  double duration_s = 0.0;  // simulated seconds; 0: until stopped
  /// Writes the operator's input as a script CSV (operator_input/script_input.hpp), a row per
  /// change and at least every 50 ms while connected: `--input script` replays the session.
  std::string record_input_path;
  /// End 1 s after the input is lost with the tool at rest (a script's end).
  bool end_when_input_lost = false;
  const std::atomic<bool>* stop = nullptr;  // e.g. set by SIGINT
  /// About once per wall second: (sim time, one status line).
  std::function<void(double, const std::string&)> progress;
};

/// A smooth stop: what the tool did after motion was disabled.
struct StopEvent {
  double t = 0.0;
  std::string cause;                // "deadman released", "input stale", "input lost"
  double speed_m_s = 0.0;           // of the reference when it began
  double reference_travel_m = 0.0;  // until the reference came to rest
  double tip_travel_m = 0.0;        // of the true tool tip until it came to rest (< 1 mm/s)
  double rest_after_s = -1.0;       // time to rest (-1: the session ended first)
};

struct TeleopResult {
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  bool realtime = false;
  /// Real time: wall time between the starts of consecutive control periods.
  double worst_control_period_s = 0.0;
  double mean_control_period_s = 0.0;
  long late_periods = 0;                 // periods longer than 1.5 dt
  double worst_control_compute_s = 0.0;  // one period's work (read to advance)
  int exposures = 0;
  int exposures_dropped = 0;  // real time: replaced before the camera thread took them
  int camera_frames[2] = {0, 0};
  int cam0_hole_frames = 0;          // cam0 frames whose hole detection the tracker accepted
  int cam0_frames_without_hole = 0;  // cam0 frames with no hole detected
  /// The same, counting only frames exposed while the true tip was above the mouth (before
  /// the peg itself hides the hole).
  int cam0_frames_above_mouth = 0;
  int cam0_frames_above_mouth_without_hole = 0;
  int cam1_hole_frames = 0;
  int false_hole_frames = 0;
  int yaw_target_changes = 0;
  double max_depth_m = -1e9;  // true depth of the tip below the true mouth
  double final_depth_m = 0.0;
  double hole_depth_m = 0.0;
  double peak_contact_force_N = 0.0;
  bool inserted = false;  // the tip reached 90 % of the hole's depth
  int autonomy_runs = 0;
  int autonomy_successes = 0;
  /// The stick's image directions at the tool in cam0 (at the log's rate).
  double stick_angle_min_deg = 180.0, stick_angle_max_deg = 0.0;
  int stick_mirrored_samples = 0, stick_samples = 0;
  std::vector<StopEvent> stops;
  std::vector<std::string> notes;
  std::string summary_path;
};

/// Runs a session on a mission file's robot, scene and cameras. Throws samfov::Error on a
/// session that cannot start (bad files, no input, an unwritable folder).
TeleopResult runTeleop(const mission::MissionSpec& mission, const TeleopRunOptions& options);

}  // namespace samfov::teleop
