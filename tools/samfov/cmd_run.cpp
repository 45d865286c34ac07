// samfov run MISSION.yaml --out DIR: the autonomous peg-in-hole mission in closed loop (simulator,
// rendered cameras, perception, FoV optimizer, hierarchical controller). Writes log.csv,
// events.jsonl, summary.json, run.mp4 and the plots; exit 0 on success, 3 when the mission failed
// (its files are still written), 1 on a bad mission file.
#include <CLI/CLI.hpp>

#include <unistd.h>
#include <algorithm>
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "option_checks.hpp"
#include "record_options.hpp"
#include "samfov/mission/mission_runner.hpp"
#include "samfov/mission/mission_spec.hpp"

namespace samfov::cli {
namespace {

struct RunCliOptions {
  std::string mission;
  std::string out_dir;
  std::string urdf;
  std::string gains;
  long seed = -1;
  bool no_fov = false;
  bool no_video = false;
  bool no_plot = false;
  bool quiet = false;
  mission::RecordSpec record;
};

int runMissionCli(const RunCliOptions& opt) {
  mission::MissionSpec spec = mission::loadMission(opt.mission);
  if (opt.seed >= 0) mission::applySeed(spec, static_cast<std::uint64_t>(opt.seed));
  if (opt.no_fov) spec.fov.enabled = false;
  mission::MissionRunOptions run;
  run.out_dir = opt.out_dir;
  run.urdf_path = opt.urdf;
  run.gains_path = opt.gains;
  run.video = !opt.no_video;
  run.record = opt.record;
  const bool tty = isatty(STDERR_FILENO) != 0;
  bool progress_shown = false;
  if (!opt.quiet) {
    run.progress = [&](double t, mission::MissionState state, double wall) {
      std::fprintf(stderr, "%ssamfov run: t = %5.1f s  %-10s  (%.0f s wall)%s", tty ? "\r" : "", t,
                   mission::toString(state), wall, tty ? "" : "\n");
      progress_shown = true;
    };
  }
  const mission::MissionResult r = mission::runMission(spec, run);
  if (progress_shown && tty) std::fprintf(stderr, "\n");

  std::printf("mission %s (%s base, FoV %s, seed %lu): %s%s%s\n", opt.mission.c_str(),
              mission::toString(spec.robot.mode), spec.fov.enabled ? "on" : "off",
              static_cast<unsigned long>(spec.seed), r.success ? "SUCCESS" : "FAILED",
              r.success ? "" : ": ", r.failure_reason.c_str());
  for (const mission::MissionEvent& e : r.events) {
    std::printf("  %7.2f s  %-10s -> %-10s %s\n", e.t, mission::toString(e.from),
                mission::toString(e.to), e.reason.c_str());
  }
  std::printf(
      "  true insertion depth %.1f mm of %.1f mm when verified (max %.1f mm), peak contact "
      "force %.1f N, %d retries\n",
      std::max(0.0, r.inserted_depth_m) * 1e3, r.hole_depth_m * 1e3,
      std::max(0.0, r.max_depth_m) * 1e3, r.peak_contact_force_N, r.retries);
  std::printf(
      "  tracker error at insert: box %.1f mm, hole %.1f mm; the insertion's hole frame %.1f mm "
      "off the true axis; false holes %d of %d frames\n",
      r.box_error_at_insert_m * 1e3, r.hole_error_at_insert_m * 1e3,
      r.insertion_lateral_error_m * 1e3, r.false_hole_frames, r.camera_frames);
  const mission::StageTimes& s = r.stages;
  std::printf(
      "  %.1f s simulated in %.1f s wall: physics %.1f, control %.1f, rendering %.1f, "
      "perception %.1f, FoV %.1f, log/video %.1f s\n",
      r.sim_time_s, r.wall_time_s, s.physics, s.control, s.rendering, s.perception, s.fov,
      s.mission);
  for (const std::string& note : r.notes) std::printf("  note: %s\n", note.c_str());
  if (!opt.out_dir.empty()) std::printf("  wrote %s\n", r.summary_path.c_str());
  std::fflush(stdout);
  if (!opt.no_plot && !opt.out_dir.empty()) {
    std::string message;
    if (mission::runMissionPlots(opt.out_dir, &message) != 0) {
      std::fprintf(stderr, "samfov run: warning: plotting failed (%s); the run folder is written\n",
                   message.c_str());
    }
  }
  return r.success ? 0 : 3;
}

const Registrar registrar("run", [](CLI::App& app) -> std::function<int()> {
  auto opt = std::make_shared<RunCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "run", "Run an autonomous peg-in-hole mission (datasets/missions/README.md) in closed loop");
  sub->add_option("mission", opt->mission, "mission YAML file")->required();
  sub->add_option("--out", opt->out_dir, "run folder")->required();
  sub->add_option("--seed", opt->seed,
                  "re-seed every random source (noise, model and "
                  "calibration error)")
      ->check(numberIn(0, 1000000000));
  sub->add_flag("--no-fov", opt->no_fov, "hold the yaw (the FoV optimizer off)");
  sub->add_flag("--no-video", opt->no_video, "skip run.mp4");
  sub->add_flag("--no-plot", opt->no_plot, "skip the matplotlib plots");
  sub->add_option("--urdf", opt->urdf, "robot URDF, the truth (default: the mission's)");
  sub->add_option("--gains", opt->gains, "controller gains YAML");
  sub->add_flag("--quiet", opt->quiet, "no progress line");
  addRecordOptions(sub, &opt->record,
                   "also write the run as a dataset (ASL/EuRoC layout, datasets/README.md): "
                   "cam0/, cam1/, joints/, groundtruth/");
  return [opt] { return runMissionCli(*opt); };
});

}  // namespace
}  // namespace samfov::cli
