#pragma once
/// @file
/// `samfov run`: the autonomous peg-in-hole mission in closed loop. The truth is the Bullet
/// simulator at 1 kHz with contact (the peg, the box and its hole); cam0 and cam1 are rendered
/// from the true state at mid-exposure and reach samfov's perception (tracked AprilTag detector,
/// box pose, hole detector, world-frame TargetTracker) after their latency; the FoV optimizer
/// re-plans the base yaw at its rate on the tracker's estimates; PegInHoleTask turns the
/// estimates into task 1's reference; the hierarchical controller closes the loop. The mission
/// acts only on the estimates: the truth is used for rendering, the log and the summary.
/// Single-threaded and deterministic for a seed.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "samfov/mission/loop_recorder.hpp"
#include "samfov/mission/mission_spec.hpp"
#include "samfov/mission/peg_in_hole.hpp"

namespace samfov::mission {

struct MissionRunOptions {
  /// Run folder (log.csv, events.jsonl, summary.json, run.mp4, plots); empty: nothing written.
  std::string out_dir;
  std::string urdf_path;   // overrides the mission's robot
  std::string gains_path;  // controller gains file (default models/controller/default_gains.yaml)
  bool video = true;       // and the mission's `video` key
  /// `--record DIR`: the run as a dataset (loop_recorder.hpp); record.dir empty: none.
  RecordSpec record;
  /// Called about once per second of wall time with (sim time, state, wall time).
  std::function<void(double, MissionState, double)> progress;
};

/// Wall time of each stage of the loop, s.
struct StageTimes {
  double physics = 0.0;
  double control = 0.0;
  double rendering = 0.0;
  double perception = 0.0;
  double fov = 0.0;
  double mission = 0.0;  // the state machine, logging and the video
};

struct MissionResult {
  bool success = false;
  std::string failure_reason;
  MissionState final_state = MissionState::kSearch;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  StageTimes stages;
  std::vector<MissionEvent> events;
  /// True insertion depth of the tool tip below the true hole's mouth (simulator), m.
  double final_depth_m = 0.0;      // at the end (after retract: above the mouth, negative)
  double inserted_depth_m = -1.0;  // when verify confirmed the insertion (-1: never)
  double max_depth_m = -1e9;
  double hole_depth_m = 0.0;
  double peak_contact_force_N = 0.0;  // true contact force on the peg (simulator)
  int retries = 0;
  int camera_frames = 0;
  int camera_fault_frames = 0;  // exposures a camera fault acted on (camera_faults)
  /// The tracker's answers to the fused frames: "box_<FrameResult>" and "hole_<FrameResult>"
  /// counts ("box_accepted", "hole_no_joint_state", ...).
  std::map<std::string, int> frame_results;
  int hole_seen_cam0_frames = 0;  // cam0 frames whose hole detection was accepted
  int false_hole_frames = 0;      // hole reported found more than 10 mm from the truth
  int yaw_target_changes = 0;
  double final_yaw_rad = 0.0;
  /// Tracker's position error against the truth at the start of insert (NaN if never), m.
  double box_error_at_insert_m = 0.0;
  double hole_error_at_insert_m = 0.0;
  /// The hole frame the first insertion used against the true hole: the mouth's offset across
  /// the true axis (what the peg must absorb), m (NaN if never inserted).
  double insertion_lateral_error_m = 0.0;
  std::vector<std::string> notes;
  std::string summary_path;
};

/// Runs the mission. Throws samfov::Error on a mission the robot cannot start (bad files, a
/// start outside the limits) or an unwritable run folder; a mission that fails still writes its
/// log, summary and video and returns success = false.
MissionResult runMission(const MissionSpec& mission, const MissionRunOptions& options);

/// tools/plot_run.py of this source tree; runs it on a run folder (0 on success).
int runMissionPlots(const std::string& out_dir, std::string* message);

}  // namespace samfov::mission
