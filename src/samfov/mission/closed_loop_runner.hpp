#pragma once
/// @file
/// The closed loop of `samfov sim`: a scenario's controller (with its own, possibly perturbed
/// model) drives the Bullet simulator (the truth) through RobotInterface at 1 kHz,
/// single-threaded and deterministic. Writes DIR/log.csv and DIR/summary.json.

#include <functional>
#include <string>
#include <vector>

#include "samfov/mission/run_metrics.hpp"
#include "samfov/mission/scenario.hpp"
#include "samfov/mission/sim_camera_recorder.hpp"

namespace samfov::mission {

struct RunOptions {
  /// Run folder; created if missing. Empty: nothing is written (tests).
  std::string out_dir;
  /// Robot URDF (the truth); overrides the scenario's `urdf`; empty: the scenario's, else
  /// models/sam.urdf.
  std::string urdf_path;
  /// The controller's gains file; empty: models/controller/default_gains.yaml. The scenario's
  /// `gains:` section is applied on top of it.
  std::string gains_path;
  /// Called about every `progress_period_s` of wall time with (sim time, duration, wall time).
  std::function<void(double, double, double)> progress;
  double progress_period_s = 1.0;
  /// Called for every 1 kHz step (tests use it to check identities along the run).
  std::function<void(const StepSample&)> on_step;
  /// `--record DIR`: cam0 and cam1 rendered from the truth and recorded with the joints and the
  /// truth as a dataset (sim_camera_recorder.hpp); record.record.dir empty: none.
  SimRecordSpec record;
};

struct RunResult {
  RunSummary summary;
  std::string log_path;      // empty when out_dir is empty
  std::string summary_path;  // empty when out_dir is empty
  int log_rows = 0;
  /// Things the reader of summary.json should know (e.g. a clamped yaw target).
  std::vector<std::string> notes;
  double yaw_target_used_rad = 0.0;  // after clamping to what the arm can follow
};

/// Runs the scenario. Throws samfov::Error (naming the scenario file and field) on a scenario
/// the robot cannot start from, or when the run folder cannot be written.
RunResult runScenario(const Scenario& scenario, const RunOptions& options);

/// Name of a controller status code as written in log.csv ("ok", "saturated_scaled", ...).
std::string statusName(int code);

/// tools/plot_sim.py of this source tree.
std::string plotScriptPath();
/// Runs `/usr/bin/python3 tools/plot_sim.py out_dir` and returns its exit code (127 if the
/// interpreter cannot be started). Non-real-time.
int runPlotScript(const std::string& out_dir, std::string* message);
/// Runs `/usr/bin/python3 tools/<script_name> out_dir` (the same way).
int runToolScript(const std::string& script_name, const std::string& out_dir, std::string* message);

}  // namespace samfov::mission
