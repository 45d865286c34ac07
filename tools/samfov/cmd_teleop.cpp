// samfov teleop MISSION.yaml: shared-control teleoperation on the simulator. The operator
// (a game controller, a scripted CSV, or the web page) drives the tool; the FoV optimizer drives
// the base yaw unless the operator takes it; the page (--http) shows cam0 and cam1 live with
// the detections, the hole estimate, the stick's image directions and the FoV terms. Writes
// log.csv, events.jsonl, summary.json and teleop.png with --out. Exit 0, 1 on a bad file or option.
#include <CLI/CLI.hpp>

#include <unistd.h>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "option_checks.hpp"
#include "samfov/core/error.hpp"
#include "samfov/mission/closed_loop_runner.hpp"
#include "samfov/mission/mission_spec.hpp"
#include "samfov/operator_input/script_input.hpp"
#include "samfov/operator_input/sdl_input.hpp"
#include "samfov/operator_web/operator_server.hpp"
#include "samfov/teleop/teleop_config.hpp"
#include "samfov/teleop/teleop_runner.hpp"

namespace samfov::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop.store(true); }

struct TeleopCliOptions {
  std::string mission;
  std::vector<std::string> input;
  std::string http;
  std::string config;
  std::string frame;
  std::string out_dir;
  std::string record_input;
  std::string urdf;
  std::string gains;
  double duration_s = 0.0;
  long seed = -1;
  bool fast = false;
  bool no_fov = false;
  bool no_plot = false;
  bool quiet = false;
};

/// The page's frames and state, from the camera thread to the server.
class ServerObserver : public teleop::TeleopObserver {
 public:
  explicit ServerObserver(teleop::OperatorServer& server) : server_(server) {}
  void onFrame(int camera, std::vector<std::uint8_t> jpeg) override {
    server_.publishFrame(camera, std::move(jpeg));
  }
  void onState(std::string json) override { server_.publishState(std::move(json)); }

 private:
  teleop::OperatorServer& server_;
};

/// "[HOST]:PORT" or "PORT"; the host defaults to 127.0.0.1.
teleop::OperatorServerOptions parseHttp(const std::string& text) {
  teleop::OperatorServerOptions o;
  const std::size_t colon = text.rfind(':');
  const std::string host = colon == std::string::npos ? "" : text.substr(0, colon);
  const std::string port = colon == std::string::npos ? text : text.substr(colon + 1);
  if (!host.empty()) o.host = host;
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p < 0 || p > 65535) {
    throw Error("--http", "expected [HOST]:PORT with PORT in [0, 65535], got '" + text + "'");
  }
  o.port = static_cast<int>(p);
  return o;
}

int runTeleopCli(const TeleopCliOptions& opt) {
  mission::MissionSpec spec = mission::loadMission(opt.mission);
  if (opt.seed >= 0) mission::applySeed(spec, static_cast<std::uint64_t>(opt.seed));
  if (opt.no_fov) spec.fov.enabled = false;
  teleop::TeleopRunOptions run;
  run.config =
      teleop::loadTeleopConfig(opt.config.empty() ? teleop::defaultTeleopConfigPath() : opt.config);
  if (!opt.frame.empty() && !fov::parseJoystickFrame(opt.frame, &run.config.twist_frame)) {
    throw Error("--frame", "expected 'world', 'base' or 'camera', got '" + opt.frame + "'");
  }
  run.out_dir = opt.out_dir;
  run.record_input_path = opt.record_input;
  run.urdf_path = opt.urdf;
  run.gains_path = opt.gains;
  run.realtime = !opt.fast;
  run.duration_s = opt.duration_s;

  std::unique_ptr<teleop::OperatorServer> server;
  std::unique_ptr<ServerObserver> observer;
  const teleop::OperatorServerOptions http =
      opt.http.empty() ? teleop::OperatorServerOptions{} : parseHttp(opt.http);
  if (!opt.http.empty()) {
    server = std::make_unique<teleop::OperatorServer>(http);
    server->start();
    observer = std::make_unique<ServerObserver>(*server);
    run.observer = observer.get();
  }
  std::string kind = opt.input.empty() ? (server ? "web" : "") : opt.input[0];
  std::unique_ptr<teleop::InputSource> owned;
  if (kind == "script") {
    if (opt.input.size() != 2) throw Error("--input", "expected 'script FILE'");
    owned = std::make_unique<teleop::ScriptInput>(teleop::loadInputScript(opt.input[1]));
    run.input = owned.get();
    run.end_when_input_lost = true;
  } else if (kind == "sdl") {
    owned = std::make_unique<teleop::SdlGameControllerInput>();
    run.input = owned.get();
  } else if (kind == "web") {
    if (!server) throw Error("--input web", "needs --http [HOST]:PORT");
    run.input = &server->webInput();
  } else if (kind.empty()) {
    throw Error("--input", "no input: give --input sdl, --input script FILE, or --http PORT");
  } else {
    throw Error("--input", "expected 'sdl', 'web' or 'script FILE', got '" + kind + "'");
  }
  if (kind != "script" && opt.input.size() > 1) {
    throw Error("--input", "'" + kind + "' takes no file");
  }
  if (kind != "script" && opt.duration_s <= 0.0 && opt.fast) {
    throw Error("--fast", "needs --duration or a script: a live input never ends");
  }
  if (server && !opt.quiet) {
    std::printf("samfov teleop: the operator's page is at http://%s:%d/\n", http.host.c_str(),
                server->port());
    std::fflush(stdout);
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  run.stop = &g_stop;
  const bool tty = isatty(STDERR_FILENO) != 0;
  if (!opt.quiet) {
    run.progress = [&](double t, const std::string& line) {
      std::fprintf(stderr, "%ssamfov teleop: t = %6.1f s  %s%s", tty ? "\r" : "", t, line.c_str(),
                   tty ? "   " : "\n");
    };
  }
  const teleop::TeleopResult r = teleop::runTeleop(spec, run);
  if (tty && !opt.quiet) std::fprintf(stderr, "\n");
  if (server) server->stop();
  std::printf("teleop %s (%s, FoV %s, %s): %.1f s simulated in %.1f s wall\n", opt.mission.c_str(),
              run.input->describe().c_str(), spec.fov.enabled ? "on" : "off",
              r.realtime ? "real time" : "fast", r.sim_time_s, r.wall_time_s);
  if (r.realtime) {
    std::printf("  control period: worst %.2f ms, mean %.3f ms, %ld late (> 1.5 ms)\n",
                r.worst_control_period_s * 1e3, r.mean_control_period_s * 1e3, r.late_periods);
  }
  std::printf(
      "  cam0: %d frames, %d with the hole accepted, %d without a hole detected (%d of "
      "the %d exposed with the peg above the mouth); cam1: %d frames, %d with the hole\n",
      r.camera_frames[0], r.cam0_hole_frames, r.cam0_frames_without_hole,
      r.cam0_frames_above_mouth_without_hole, r.cam0_frames_above_mouth, r.camera_frames[1],
      r.cam1_hole_frames);
  std::printf(
      "  true depth max %.1f mm of %.1f mm (%s), peak contact %.1f N; autonomy %d runs, "
      "%d inserted\n",
      std::max(0.0, r.max_depth_m) * 1e3, r.hole_depth_m * 1e3,
      r.inserted ? "inserted" : "not inserted", r.peak_contact_force_N, r.autonomy_runs,
      r.autonomy_successes);
  if (r.stick_samples > 0) {
    std::printf("  stick right/up in cam0's image: %.1f to %.1f deg apart, mirrored in %d of %d\n",
                r.stick_angle_min_deg, r.stick_angle_max_deg, r.stick_mirrored_samples,
                r.stick_samples);
  }
  for (const teleop::StopEvent& s : r.stops) {
    std::printf(
        "  stop at %.2f s (%s) from %.1f mm/s: reference %.1f mm, tip %.1f mm, rest after "
        "%.2f s\n",
        s.t, s.cause.c_str(), s.speed_m_s * 1e3, s.reference_travel_m * 1e3, s.tip_travel_m * 1e3,
        s.rest_after_s);
  }
  for (const std::string& note : r.notes) std::printf("  note: %s\n", note.c_str());
  if (!opt.out_dir.empty()) std::printf("  wrote %s\n", r.summary_path.c_str());
  std::fflush(stdout);
  if (!opt.no_plot && !opt.out_dir.empty()) {
    std::string message;
    if (mission::runToolScript("plot_teleop.py", opt.out_dir, &message) != 0) {
      std::fprintf(stderr,
                   "samfov teleop: warning: plotting failed (%s); the session folder is written\n",
                   message.c_str());
    }
  }
  return 0;
}

const Registrar registrar("teleop", [](CLI::App& app) -> std::function<int()> {
  auto opt = std::make_shared<TeleopCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "teleop", "Shared-control teleoperation on the simulator (README \"Teleoperation\")");
  sub->add_option("mission", opt->mission, "mission YAML file (robot, scene, cameras, FoV)")
      ->required();
  sub->add_option("--input", opt->input, "sdl | web | script FILE (default: web with --http)")
      ->expected(1, 2);
  sub->add_option("--http", opt->http,
                  "serve the operator's page on [HOST]:PORT (HOST default 127.0.0.1)");
  sub->add_option("--config", opt->config, "teleop settings (default models/teleop/default.yaml)");
  sub->add_option("--frame", opt->frame, "world | base | camera: the stick's frame at the start");
  sub->add_option("--out", opt->out_dir, "session folder: log.csv, events.jsonl, summary.json");
  sub->add_option("--record-input", opt->record_input,
                  "write the operator's input as a script CSV (replay with --input script FILE)");
  sub->add_option("--duration", opt->duration_s, "simulated seconds (default: until stopped)")
      ->check(numberIn(0.0, 1e6));
  sub->add_flag("--fast", opt->fast,
                "simulated time as fast as the machine runs, deterministic (scripts, tests)");
  sub->add_flag("--no-plot", opt->no_plot, "skip teleop.png (matplotlib)");
  sub->add_flag("--no-fov", opt->no_fov, "hold the yaw at the start (the FoV optimizer off)");
  sub->add_option("--seed", opt->seed, "re-seed every random source")
      ->check(numberIn(0, 1000000000));
  sub->add_option("--urdf", opt->urdf, "robot URDF, the truth (default: the mission's)");
  sub->add_option("--gains", opt->gains, "controller gains YAML");
  sub->add_flag("--quiet", opt->quiet, "no progress line");
  return [opt] { return runTeleopCli(*opt); };
});

}  // namespace
}  // namespace samfov::cli
