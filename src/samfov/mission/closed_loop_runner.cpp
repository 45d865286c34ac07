#include "samfov/mission/closed_loop_runner.hpp"
#include "samfov/core/input_file.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "samfov/control/controller_gains_io.hpp"
#include "samfov/control/setpoint_shaper.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/resources.hpp"
#include "samfov/mission/ee_trajectory.hpp"
#include "samfov/mission/loop_setup.hpp"
#include "samfov/mission/run_log.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/sim/bullet_simulator.hpp"
#include "samfov/sim/fault_injector.hpp"

extern char** environ;

namespace samfov::mission {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::string fmt(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

bool allFinite(const StepSample& s) {
  return s.q.allFinite() && s.qd.allFinite() && s.tau.allFinite() && s.p_W_E.allFinite() &&
         s.q_W_E.coeffs().allFinite() && std::isfinite(s.base_yaw_rate_ref) &&
         std::isfinite(s.yaw_des);
}

}  // namespace

std::string statusName(int code) {
  if (code < 0 || code >= kControlStatusCount) return "unknown_" + std::to_string(code);
  return toString(static_cast<ControlStatus>(code));
}

RunResult runScenario(const Scenario& scenario, const RunOptions& options) {
  RunResult result;
  const std::string urdf = !options.urdf_path.empty()    ? options.urdf_path
                           : !scenario.urdf_path.empty() ? scenario.urdf_path
                                                         : defaultUrdfPath();
  const RobotModel truth = loadUrdf(urdf);
  checkInitialState(scenario, truth,
                    scenario.source_file.empty() ? "scenario" : scenario.source_file);
  const RobotModel controller_model = perturbModel(truth, scenario.model_error);
  ControllerGains gains = scenarioGains(scenario, options.gains_path, result.notes);

  const SimParams sim_params = simParams(scenario);
  BulletSimulator sim(truth, sim_params);
  sim.reset(scenario.initial_q);
  const bool suspended = sim_params.suspension.enabled;
  matchGainsToTruth(scenario, sim, gains);
  const auto tiltOf = [&](const PlatformTiltState& tilt) {
    return tiltTransform(tilt.roll, tilt.pitch, sim.suspensionPoint());
  };
  const auto trueTilt = [&]() { return tiltOf(sim.platformTilt()); };
  // The loop reaches the robot only through RobotInterface; the simulator's truth accessors are
  // used for the log and the metrics only.
  // Faults (scenario key `faults`) sit between the loop and the truth.
  FaultInjector faulty(sim, truth, scenario.faults);
  RobotInterface& robot = scenario.faults.empty() ? static_cast<RobotInterface&>(sim) : faulty;
  const double dt = robot.period();
  const long steps = std::lround(scenario.duration_s / dt);

  ControllerAdapter controller(scenario.controller, controller_model, gains, scenario.mode, dt);
  controller.reset(robot.read());

  // References: hold the true initial tool-tip pose and yaw (the controller's kinematics equal
  // the truth's; perturbModel changes only inertial parameters).
  RobotData truth_data;
  TaskReferences references = holdCurrentReferences(truth, truth_data, scenario.initial_q);
  // With the IMU the tool is held where the robot believes it is in W (the platform starts at
  // its static tilt; the IMU's bias shifts the belief); without it, in the tilted platform's
  // frame, as the paper assumes.
  if (suspended && gains.platform.use_imu) {
    const PlatformImu imu = robot.read().imu;
    PlatformTiltState measured;
    measured.roll = imu.roll;
    measured.pitch = imu.pitch;
    references.T_W_Ed = tiltOf(measured) * references.T_W_Ed;
  }
  EeTrajectory ee_path(references.T_W_Ed);
  if (scenario.ee_target) {
    ee_path.plan(scenario.ee_target->T_W_target, scenario.ee_target->start_s,
                 scenario.ee_target->duration_s);
  }
  YawReferenceGenerator yaw_reference(controller_model, gains.shaper);
  yaw_reference.reset(scenario.initial_q);
  const double yaw_initial = scenario.initial_q[0];
  double yaw_target = yaw_initial;
  bool yaw_step_applied = !scenario.base_yaw_target_rad.has_value();

  // Clamp the target as the generator will (for the metrics and the notes).
  if (scenario.base_yaw_target_rad) {
    const YawRange range = followableYawRange(controller_model, scenario.initial_q,
                                              gains.shaper.joint_limit_margin_rad);
    yaw_target = std::clamp(*scenario.base_yaw_target_rad, range.lower, range.upper);
    if (yaw_target != *scenario.base_yaw_target_rad) {
      result.notes.push_back(
          "base_yaw_target_deg " + fmt(*scenario.base_yaw_target_rad * kRadToDeg) + " clamped to " +
          fmt(yaw_target * kRadToDeg) + " deg (what A1 can follow with its margin)");
    }
  }
  result.yaw_target_used_rad = yaw_target;

  MetricsConfig metrics_config;
  metrics_config.yaw_step_at_s = scenario.yaw_step_at_s;
  metrics_config.yaw_initial_rad = yaw_initial;
  metrics_config.yaw_target_rad = yaw_target;
  metrics_config.track_lambda = controller.hasLambda();
  RunMetrics metrics(metrics_config);

  std::unique_ptr<RunLogWriter> log;
  if (!options.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.out_dir, ec);
    if (ec) throw Error(options.out_dir, "cannot create the run folder: " + ec.message());
    result.log_path = (std::filesystem::path(options.out_dir) / "log.csv").string();
    result.summary_path = (std::filesystem::path(options.out_dir) / "summary.json").string();
    log = std::make_unique<RunLogWriter>(result.log_path, scenario.log_decimation);
  }

  std::unique_ptr<SimCameraRecorder> recorder;
  if (!options.record.record.dir.empty()) {
    SimRecordSpec spec = options.record;
    spec.seed = scenario.noise.seed;  // the images' noise, reproducible with the scenario
    recorder = std::make_unique<SimCameraRecorder>(spec, truth, dt);
  }

  using Clock = std::chrono::steady_clock;
  const Clock::time_point wall_start = Clock::now();
  Clock::time_point last_progress = wall_start;
  RobotCommand command;
  StepSample sample;
  bool sim_failed = false;
  long position_limit_active_steps = 0;
  for (long k = 0; k < steps; ++k) {
    const RobotState state = robot.read();
    const double t = state.time_s;
    if (!yaw_step_applied && t >= scenario.yaw_step_at_s - 1e-9) {
      yaw_reference.setTarget(*scenario.base_yaw_target_rad, state.q);
      yaw_step_applied = true;
    }
    const ShapedReference yaw = k == 0 ? yaw_reference.current() : yaw_reference.advance(dt);
    references.yaw_d = yaw.position;
    references.yaw_rate_d = yaw.rate;
    references.yaw_accel_d = yaw.accel;
    if (scenario.ee_target) ee_path.evaluate(t, references);

    const ControlStatus status = controller.step(state, references, command);
    robot.write(command);

    sample.t = t;
    sample.q = sim.trueQ();
    sample.qd = sim.trueQd();
    sample.tau = command.tau;
    forwardKinematics(truth, truth_data, sample.q);
    const Eigen::Isometry3d T_W_E = suspended
                                        ? trueTilt() * framePose(truth, truth_data, truth.ee_frame)
                                        : framePose(truth, truth_data, truth.ee_frame);
    sample.platform_roll = sim.platformTilt().roll;
    sample.platform_pitch = sim.platformTilt().pitch;
    sample.p_W_E = T_W_E.translation();
    sample.q_W_E = Eigen::Quaterniond(T_W_E.linear());
    sample.p_W_Ed = references.T_W_Ed.translation();
    sample.q_W_Ed = Eigen::Quaterniond(references.T_W_Ed.linear());
    sample.yaw_des = references.yaw_d;
    sample.yaw_target = yaw_step_applied ? yaw_reference.target() : yaw_initial;
    sample.base_yaw_rate_ref = command.base_yaw_rate_ref;
    sample.status = static_cast<int>(status);
    sample.lambda_offdiag_rel =
        controller.hasLambda() && !isSafeFallback(status) ? controller.lambdaRatio() : 0.0;
    sample.finite = allFinite(sample) && std::isfinite(sample.lambda_offdiag_rel);
    metrics.add(sample);
    if (log) log->add(sample);
    if (options.on_step) options.on_step(sample);

    if (recorder) recorder->step(k, state, sim);
    robot.advance();
    if (sim.positionLimitActiveMask() != 0) ++position_limit_active_steps;
    if (!sim.healthy()) {
      sim_failed = true;
      result.notes.push_back("the simulated state became non-finite at t = " + fmt(t) +
                             " s; the run stopped");
      break;
    }
    if (options.progress && (k & 255) == 0) {
      const Clock::time_point now = Clock::now();
      if (std::chrono::duration<double>(now - last_progress).count() >= options.progress_period_s) {
        last_progress = now;
        options.progress(t, scenario.duration_s,
                         std::chrono::duration<double>(now - wall_start).count());
      }
    }
  }
  if (!scenario.faults.empty()) result.notes.push_back(faultSummary(faulty, controller));
  if (recorder) {
    recorder->close();
    char rendering[96];
    std::snprintf(rendering, sizeof(rendering), "; rendering %.1f s", recorder->renderWallS());
    result.notes.push_back(recordSummary(recorder->recorder()) + rendering);
  }
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  result.summary = metrics.summary(wall_s);
  if (sim_failed) ++result.summary.nonfinite_count;
  result.summary.position_limit_active_steps = position_limit_active_steps;
  result.summary.velocity_limit_exceeded_steps = sim.velocityLimitExceededCount();
  if (sim.nonfiniteCommandCount() > 0) {
    result.notes.push_back(std::to_string(sim.nonfiniteCommandCount()) +
                           " non-finite command entries were replaced by 0 by the simulator");
  }

  if (log) {
    log->close();
    result.log_rows = log->rowsWritten();
    std::map<std::string, std::string> extra{
        {"scenario", scenario.source_file},
        {"description", scenario.description},
        {"urdf", urdf},
        {"mode", toString(scenario.mode)},
        {"controller", toString(scenario.controller)},
        {"model_error", scenario.nominalModel() ? "nominal" : "perturbed"},
        // What the plot shows: deviation from the held pose, or tracking of a moving reference.
        {"ee_reference", scenario.ee_target ? "moving" : "held"},
    };
    std::string notes;
    for (const std::string& note : result.notes) notes += (notes.empty() ? "" : "; ") + note;
    extra["notes"] = notes;
    writeSummaryJson(result.summary_path, result.summary, statusName, extra);
    // The gains and the scenario as used, so the folder reproduces the run.
    std::ofstream gains_out((std::filesystem::path(options.out_dir) / "gains.yaml").string());
    gains_out << controllerGainsToYaml(gains);
    if (unreadableFileReason(scenario.source_file).empty()) {
      std::error_code ec;
      std::filesystem::copy_file(scenario.source_file,
                                 std::filesystem::path(options.out_dir) / "scenario.yaml",
                                 std::filesystem::copy_options::overwrite_existing, ec);
    }
  }
  return result;
}

std::string plotScriptPath() { return dataPath("tools/plot_sim.py"); }

int runPlotScript(const std::string& out_dir, std::string* message) {
  return runToolScript("plot_sim.py", out_dir, message);
}

int runToolScript(const std::string& script_name, const std::string& out_dir,
                  std::string* message) {
  const std::string python = "/usr/bin/python3";
  const std::string script = dataPath("tools/" + script_name);
  std::vector<std::string> args{python, script, out_dir};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    if (message) *message = "cannot start " + python;
    return 127;
  }
  int wstatus = 0;
  if (waitpid(pid, &wstatus, 0) < 0) {
    if (message) *message = "waitpid failed";
    return 127;
  }
  const int code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128;
  if (message) {
    *message = code == 0 ? "plots written"
                         : python + " " + script + " exited with " + std::to_string(code);
  }
  return code;
}

}  // namespace samfov::mission
