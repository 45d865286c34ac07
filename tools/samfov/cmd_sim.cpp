// samfov sim SCENARIO.yaml --out DIR: run a closed-loop scenario in the Bullet simulator and write
// DIR/log.csv, DIR/summary.json and the Fig. 3/4-style plots.
#include <CLI/CLI.hpp>

#include <unistd.h>
#include <cstdio>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "record_options.hpp"
#include "samfov/mission/closed_loop_runner.hpp"
#include "samfov/mission/scenario.hpp"

namespace samfov::cli {
namespace {

struct SimOptions {
  std::string scenario;
  std::string out_dir;
  std::string urdf;
  std::string gains;
  bool no_plot = false;
  bool quiet = false;
  mission::RecordSpec record;
};

std::string optionalText(const std::optional<double>& value, const char* unit) {
  if (!value) return "not reached";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.3f %s", *value, unit);
  return buffer;
}

int runSim(const SimOptions& opt) {
  const mission::Scenario scenario = mission::loadScenario(opt.scenario);
  mission::RunOptions run;
  run.out_dir = opt.out_dir;
  run.urdf_path = opt.urdf;
  run.gains_path = opt.gains;
  run.record.record = opt.record;
  const bool tty = isatty(STDERR_FILENO) != 0;
  bool progress_shown = false;
  if (!opt.quiet) {
    run.progress = [&](double t, double duration, double wall) {
      std::fprintf(stderr, "%ssamfov sim: t = %.1f / %.1f s (%3.0f %%), %.0fx real time%s",
                   tty ? "\r" : "", t, duration, 100.0 * t / duration, wall > 0 ? t / wall : 0.0,
                   tty ? "" : "\n");
      progress_shown = true;
    };
  }
  const mission::RunResult result = mission::runScenario(scenario, run);
  if (progress_shown && tty) std::fprintf(stderr, "\n");
  const mission::RunSummary& s = result.summary;

  std::printf(
      "scenario %s (%s base, %s controller), %.2f s simulated in %.2f s (%.1fx real time)\n",
      opt.scenario.c_str(), mission::toString(scenario.mode),
      mission::toString(scenario.controller), s.sim_time_s, s.wall_time_s, s.real_time_factor);
  // The figures that fit the scenario: a yaw step's response, the tracking error of a moving
  // tool, the deviation of a held tool (docs/architecture.md, Scenario metrics).
  const bool yaw_step = scenario.base_yaw_target_rad.has_value();
  const bool tool_moves = scenario.ee_target.has_value();
  if (yaw_step) {
    std::printf(
        "  yaw: step %.2f deg at %.2f s to %.3f deg, final %.3f deg, 2 %% settle %s, overshoot "
        "%.3f deg\n",
        s.yaw_step_deg, s.yaw_step_at_s, s.yaw_target_deg, s.yaw_final_deg,
        optionalText(s.yaw_settle_time_s, "s").c_str(), s.yaw_overshoot_deg);
  } else {
    std::printf("  yaw: held (no yaw step), final %.3f deg\n", s.yaw_final_deg);
  }
  if (tool_moves) {
    std::printf(
        "  EE tracking error (true tool tip vs the moving reference, in W): max %.4g mm, %.4g "
        "deg\n",
        s.ee_pos_err_max_m * 1e3, s.ee_rot_err_max_deg);
  } else {
    std::printf(
        "  EE deviation from the pose at %.2f s (in W): max %.4g mm, %.4g deg; final %.4g mm\n",
        s.yaw_step_at_s, s.ee_pos_dev_max_m * 1e3, s.ee_rot_dev_max_deg,
        s.ee_pos_dev_final_m * 1e3);
    if (yaw_step) {
      std::printf("  EE coupling deviation (quasi-static shift removed): %.4g mm\n",
                  s.ee_pos_coupling_max_m * 1e3);
    }
  }
  if (s.platform_roll_max_deg > 0.0 || s.platform_pitch_max_deg > 0.0) {
    std::printf(
        "  platform: max |roll| %.3f deg, |pitch| %.3f deg, change from the step %.3f deg\n",
        s.platform_roll_max_deg, s.platform_pitch_max_deg, s.platform_tilt_change_max_deg);
  }
  if (!tool_moves) {
    std::printf("  EE static deviation before %.2f s: %.4g mm (max %.4g mm), %.4g deg\n",
                s.yaw_step_at_s, s.ee_pos_dev_static_m * 1e3, s.ee_pos_dev_static_max_m * 1e3,
                s.ee_rot_dev_static_deg);
  }
  if (s.has_lambda) {
    std::printf("  Lambda off-diagonal blocks: max %.3g relative\n", s.lambda_offdiag_max_rel);
  }
  std::printf("  status:");
  for (const auto& [code, count] : s.status_counts) {
    std::printf(" %s=%ld", mission::statusName(code).c_str(), count);
  }
  std::printf("; non-finite steps %ld\n", s.nonfinite_count);
  for (const std::string& note : result.notes) std::printf("  note: %s\n", note.c_str());
  std::printf("  wrote %s (%d rows) and %s\n", result.log_path.c_str(), result.log_rows,
              result.summary_path.c_str());

  std::fflush(stdout);
  if (!opt.no_plot) {
    std::string message;
    const int code = mission::runPlotScript(opt.out_dir, &message);
    if (code != 0) {
      std::fprintf(stderr,
                   "samfov sim: warning: plotting failed (%s); log.csv and summary.json were "
                   "written\n",
                   message.c_str());
    }
  }
  return 0;
}

const Registrar registrar("sim", [](CLI::App& app) -> std::function<int()> {
  auto opt = std::make_shared<SimOptions>();
  CLI::App* sub = app.add_subcommand(
      "sim", "Run a closed-loop scenario (datasets/scenarios/README.md) in the Bullet simulator");
  sub->add_option("scenario", opt->scenario, "scenario YAML file")->required();
  sub->add_option("--out", opt->out_dir, "run folder for log.csv, summary.json and plots")
      ->required();
  sub->add_option("--urdf", opt->urdf, "robot URDF, the truth (default: models/sam.urdf)");
  sub->add_option("--gains", opt->gains,
                  "controller gains YAML (default: models/controller/default_gains.yaml); the "
                  "scenario's gains: section applies on top");
  sub->add_flag("--no-plot", opt->no_plot, "skip the matplotlib plots");
  sub->add_flag("--quiet", opt->quiet, "no progress line");
  addRecordOptions(sub, &opt->record,
                   "also render cam0 and cam1 from the truth at 30 Hz and write them, the joints "
                   "and the truth as a dataset (ASL/EuRoC layout, datasets/README.md)");
  return [opt] { return runSim(*opt); };
});

}  // namespace
}  // namespace samfov::cli
