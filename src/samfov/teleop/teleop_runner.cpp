#include "samfov/teleop/teleop_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <thread>

#include <pthread.h>
#include <sched.h>

#include <nlohmann/json.hpp>

#include "samfov/core/error.hpp"
#include "samfov/fov/fov_config.hpp"
#include "samfov/mission/camera_rig.hpp"
#include "samfov/mission/closed_loop_runner.hpp"
#include "samfov/mission/loop_setup.hpp"
#include "samfov/mission/peg_in_hole.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/sim/bullet_simulator.hpp"
#include "samfov/teleop/camera_worker.hpp"
#include "samfov/teleop/operator_frame.hpp"
#include "samfov/teleop/shared_control.hpp"
#include "samfov/teleop/tool_reference.hpp"
#include "samfov/teleop/virtual_fixture.hpp"

namespace samfov::teleop {
namespace {

using Clock = std::chrono::steady_clock;
using mission::MissionState;
constexpr double kHoleMemoryS = 10.0;    // the fixture keeps a hole estimate this long unseen
constexpr double kContactLeadM = 0.004;  // a lead beyond this is a push on a surface

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The operator's yaw: the stick's rate, acceleration-limited, clamped to what A1 can follow.
struct OperatorYaw {
  double position = 0.0, rate = 0.0, accel = 0.0;
  void step(double dt, double rate_cmd, const TeleopLimits& L, const YawRange& range) {
    const double target = std::clamp(rate_cmd, -L.yaw_rate_rad_s, L.yaw_rate_rad_s);
    const double dv = std::clamp(target - rate, -L.yaw_accel_rad_s2 * dt, L.yaw_accel_rad_s2 * dt);
    // Brake before the followable range's ends, as the tool does before the workspace's faces.
    double r = rate + dv;
    r = std::clamp(r, -std::sqrt(2.0 * L.yaw_accel_rad_s2 * std::max(0.0, position - range.lower)),
                   std::sqrt(2.0 * L.yaw_accel_rad_s2 * std::max(0.0, range.upper - position)));
    accel = (r - rate) / dt;
    rate = r;
    position = std::clamp(position + rate * dt, range.lower, range.upper);
  }
};

void writeInputRow(std::ofstream& out, double t, const OperatorInput& in) {
  char row[256];
  const auto& a = in.axes;
  const auto& b = in.buttons;
  std::snprintf(row, sizeof(row), "%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%d,%d,%d\n", t, a[0], a[1],
                a[2], a[3], a[4], a[5], b[0] ? 1 : 0, b[1] ? 1 : 0, b[2] ? 1 : 0, b[3] ? 1 : 0);
  out << row;
}

struct ActiveStop {
  StopEvent event;
  Eigen::Vector3d p_ref0 = Eigen::Vector3d::Zero(), p_tip0 = Eigen::Vector3d::Zero();
  bool reference_rested = false;
};

const char* stopCause(InputStatus status) {
  return status == InputStatus::kLost    ? "input lost"
         : status == InputStatus::kStale ? "input stale"
                                         : "deadman released";
}

}  // namespace

TeleopResult runTeleop(const mission::MissionSpec& mission, const TeleopRunOptions& options) {
  if (!options.input) throw Error("samfov teleop", "no input source");
  const Clock::time_point wall_start = Clock::now();
  TeleopResult result;
  result.realtime = options.realtime;
  const TeleopConfig& config = options.config;
  const mission::Scenario& robot_spec = mission.robot;
  const std::string where = mission.source_file.empty() ? "mission" : mission.source_file;
  const std::string urdf = !options.urdf_path.empty()      ? options.urdf_path
                           : !robot_spec.urdf_path.empty() ? robot_spec.urdf_path
                                                           : defaultUrdfPath();
  const RobotModel truth = loadUrdf(urdf);
  mission::checkInitialState(robot_spec, truth, where);
  const Scene scene = loadScene(mission.scene_path);
  const RobotModel belief = perturbModel(truth, robot_spec.model_error);
  ControllerGains gains = mission::scenarioGains(robot_spec, options.gains_path, result.notes);

  const SimParams sim_params = mission::simParams(robot_spec);
  BulletSimulator sim(truth, sim_params);
  sim.addStaticScene(scene);
  sim.reset(robot_spec.initial_q);
  mission::matchGainsToTruth(robot_spec, sim, gains);
  const bool suspended = sim_params.suspension.enabled;
  const bool use_imu = suspended && gains.platform.use_imu;
  RobotInterface& robot = sim;
  const double dt = robot.period();

  std::vector<mission::CameraRig> rigs = mission::makeCameraRigs(mission, truth, scene);
  const CameraModel cam0_belief = rigs[0].belief;
  std::optional<fov::FovConfig> fov_config;
  if (mission.fov.enabled) {
    fov_config = fov::loadFovConfig(mission.fov.config_path.empty() ? fov::defaultFovConfigPath()
                                                                    : mission.fov.config_path);
    // The optimizer scores the stick's image directions in the frame the operator drives in.
    fov_config->joystick_frame = config.twist_frame;
  }
  CameraWorker worker(truth, belief, scene, std::move(rigs), mission.seed, fov_config, gains.shaper,
                      mission.fov.rate_hz, options.observer);

  mission::ControllerAdapter controller(robot_spec.controller, belief, gains, robot_spec.mode, dt);
  controller.reset(robot.read());
  RobotData belief_data, truth_data;
  const auto believedTilt = [&](const RobotState& s) {
    return use_imu ? mission::tiltTransform(s.imu.roll, s.imu.pitch, gains.platform.p_W_S)
                   : Eigen::Isometry3d::Identity();
  };
  const auto trueTilt = [&]() {
    const PlatformTiltState tilt = sim.platformTilt();
    return suspended ? mission::tiltTransform(tilt.roll, tilt.pitch, sim.suspensionPoint())
                     : Eigen::Isometry3d::Identity();
  };

  RobotState state = robot.read();
  forwardKinematics(belief, belief_data, state.q);
  ToolReference tool(config.limits);
  tool.reset(believedTilt(state) * framePose(belief, belief_data, belief.ee_frame));
  TaskReferences references;
  tool.writeTo(references);
  references.yaw_d = robot_spec.initial_q[0];
  YawReferenceGenerator yaw_gen(belief, gains.shaper);
  yaw_gen.reset(robot_spec.initial_q);
  OperatorYaw operator_yaw;
  SharedControl shared(config);
  std::unique_ptr<mission::PegInHoleTask> task;
  bool operator_had_yaw = shared.operatorHasYaw();
  if (operator_had_yaw) operator_yaw.position = robot_spec.initial_q[0];
  YawRange yaw_range = followableYawRange(belief, state.q, gains.shaper.joint_limit_margin_rad);

  // The run folder.
  std::ofstream log, events;
  const std::filesystem::path out(options.out_dir);
  if (!options.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) throw Error(options.out_dir, "cannot create the run folder: " + ec.message());
    log.open(out / "log.csv");
    if (!log) throw Error((out / "log.csv").string(), "cannot open the log for writing");
    log << "t [s],ee_x [m],ee_y [m],ee_z [m],ee_des_x [m],ee_des_y [m],ee_des_z [m],"
           "yaw [rad],yaw_des [rad],yaw_target [rad],input_status [0 ok/1 stale/2 lost],"
           "deadman [0/1],motion_enabled [0/1],control [0 operator/1 autonomy],"
           "yaw_source [0 fov/1 operator],twist_frame [0 world/1 base/2 camera],"
           "fixture_active [0/1],box_tracked [0/1],hole_tracked [0/1],cam0_hole [0/1],"
           "depth_true [m],contact_force [N],control_period [ms],stick_angle [deg],"
           "stick_mirrored [0/1],state\n";
    events.open(out / "events.jsonl");
  }
  const auto event = [&](double t, const std::string& what, const std::string& detail) {
    if (events)
      events << nlohmann::json{{"t", t}, {"event", what}, {"detail", detail}}.dump() << '\n';
  };
  event(0.0, "start", options.input->describe());
  std::ofstream input_record;
  if (!options.record_input_path.empty()) {
    input_record.open(options.record_input_path);
    if (!input_record) throw Error(options.record_input_path, "cannot open for writing");
    input_record << "# samfov teleop: the input of " << options.input->describe() << "\nt [s]";
    for (const char* a : kAxisNames) input_record << ',' << a;
    for (const char* b : kButtonNames) input_record << ',' << b;
    input_record << '\n';
  }
  OperatorInput recorded_input, last_input;
  double recorded_t = -1.0, last_live_input_t = -1.0;

  const double camera_period = 1.0 / mission.camera_rate_hz;
  const long latency_steps = std::lround(mission.cam0.latency_s / dt);
  long next_exposure_step = 0;
  int exposure_index = 0;
  std::deque<std::pair<long, Exposure>> pending;  // fast mode: frames waiting for their latency
  if (options.realtime) {
    // The camera thread renders with Mesa's llvmpipe, which would otherwise start a thread per
    // core and take the loop's core as well; it also runs at a lower priority (camera_worker).
    setenv("LP_NUM_THREADS", "1", 0);
    worker.start();
    // The loop itself asks for SCHED_FIFO, as a robot's control thread would; without the
    // privilege it runs as a normal thread (noted).
    sched_param sp{};
    sp.sched_priority = 20;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0) {
      result.notes.push_back("the control loop ran with SCHED_FIFO priority 20");
    } else {
      result.notes.push_back("the control loop ran without real-time priority (no privilege)");
    }
  }
  PerceptionSnapshot snap;
  long applied_fov_version = -1;
  double applied_fov_target = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Isometry3d T_W_H_true = scene.T_W_H();
  const int peg_body = truth.frames[truth.ee_frame].body;
  RobotCommand command;
  std::optional<ActiveStop> stop;
  bool was_enabled = false;
  InputStatus last_status = InputStatus::kLost;
  fov::JoystickFrame last_frame = config.twist_frame;
  double lost_at = -1.0;
  double contact_force = 0.0;
  double sum_period = 0.0;
  long periods = 0;
  long log_counter = 0;
  Clock::time_point last_progress = wall_start;
  const Clock::time_point loop_start = Clock::now();
  Clock::time_point last_tick = loop_start;
  std::optional<mission::MissionInputs> last_inputs;
  FixtureTwist fixture;
  std::optional<Eigen::Isometry3d> last_hole;
  double last_hole_t = 0.0;
  Eigen::Vector3d p_tip_prev = Eigen::Vector3d::Zero();
  double tip_speed = 0.0;
  const long max_steps = options.duration_s > 0.0 ? std::lround(options.duration_s / dt)
                                                  : std::numeric_limits<long>::max();

  for (long k = 0; k < max_steps; ++k) {
    const double t = k * dt;
    if (options.stop && options.stop->load()) break;
    // Real time: the period starts on the wall clock; a loop that fell behind by more than
    // 50 ms re-anchors instead of running a burst of periods back to back.
    if (options.realtime) {
      Clock::time_point due = loop_start + std::chrono::nanoseconds(std::llround(t * 1e9));
      if (Clock::now() > due + std::chrono::milliseconds(50)) {
        ++result.late_periods;
      } else {
        std::this_thread::sleep_until(due);
      }
      const Clock::time_point now = Clock::now();
      if (k > 0) {
        const double period = std::chrono::duration<double>(now - last_tick).count();
        result.worst_control_period_s = std::max(result.worst_control_period_s, period);
        if (period > 1.5 * dt) ++result.late_periods;
        sum_period += period;
        ++periods;
      }
      last_tick = now;
    }
    const Clock::time_point c0 = Clock::now();
    const std::int64_t t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    state = robot.read();
    worker.pushJointState(t_ns, state.q);
    worker.trySnapshot(&snap);

    // The operator.
    const InputReading reading = options.input->read(t);
    const OperatorCommand cmd = shared.update(reading, t);
    if (cmd.status != last_status) {
      event(t, "input", toString(cmd.status));
      last_status = cmd.status;
    }
    if (cmd.frame != last_frame) {
      event(t, "twist_frame", fov::toString(cmd.frame));
      last_frame = cmd.frame;
    }
    lost_at = cmd.status == InputStatus::kLost ? (lost_at < 0.0 ? t : lost_at) : -1.0;
    const bool live_input = reading.connected && t - reading.last_event_s <= config.input_timeout_s;
    if (input_record && live_input &&
        (recorded_t < 0.0 || t - recorded_t >= 0.05 - 1e-9 ||
         reading.input.axes != recorded_input.axes ||
         reading.input.buttons != recorded_input.buttons)) {
      writeInputRow(input_record, t, reading.input);
      recorded_input = reading.input;
      recorded_t = t;
    }
    last_live_input_t = live_input ? t : -1.0;
    last_input = reading.input;

    forwardKinematics(belief, belief_data, state.q);
    const Eigen::Isometry3d tilt = believedTilt(state);
    const Eigen::Isometry3d T_W_E = tilt * framePose(belief, belief_data, belief.ee_frame);
    const Eigen::Isometry3d T_W_C0 =
        tilt * cameraPoseInWorld(belief, belief_data, state.q, cam0_belief);
    const Eigen::Matrix3d R_W_P =
        (tilt * framePose(belief, belief_data, belief.platform_frame)).linear();
    const Eigen::Matrix3d R_W_F = operatorAxesInWorld(cmd.frame, R_W_P, T_W_C0);
    if ((k % 100) == 0)
      yaw_range = followableYawRange(belief, state.q, gains.shaper.joint_limit_margin_rad);

    // Autonomy: the button starts the insertion from the reference in force, or stops it; the
    // deadman enables it as it enables the operator's motion.
    if (cmd.autonomy_pressed || (task && !cmd.motion_enabled)) {
      if (task) {
        event(t, "autonomy",
              cmd.autonomy_pressed ? "stopped by the operator"
                                   : std::string("stopped: ") + stopCause(cmd.status));
        task.reset();
        tool.reset(references.T_W_Ed, references.T_W_Ed.linear() * references.V_d.head<3>(),
                   references.T_W_Ed.linear() * references.V_d.tail<3>());
      } else if (cmd.motion_enabled) {
        task =
            std::make_unique<mission::PegInHoleTask>(mission, gains.ee.K_P.z(), scene.hole_depth_m,
                                                     scene.hole_diameter_m, references.T_W_Ed);
        ++result.autonomy_runs;
        event(t, "autonomy", "started");
      }
    }
    fixture = FixtureTwist{};
    if (task) {
      mission::MissionInputs in;
      in.t = t;
      in.T_W_E = T_W_E;
      in.box = snap.box;
      in.hole = snap.hole;
      in.cam1_hole_updates = snap.cam1_hole_updates;
      const bool fov_drives = !cmd.operator_has_yaw && fov_config;
      in.yaw_settled =
          !fov_drives || (yaw_gen.shaper().atRest() &&
                          std::abs(state.q[0] - yaw_gen.target()) < 2.0 * M_PI / 180.0);
      in.fov_planned = !fov_drives || snap.fov_planned;
      const std::size_t before = task->events().size();
      task->update(in, references);
      for (std::size_t i = before; i < task->events().size(); ++i) {
        const mission::MissionEvent& e = task->events()[i];
        event(e.t, "mission",
              std::string(mission::toString(e.from)) + " -> " + mission::toString(e.to) + ": " +
                  e.reason);
      }
      if (task->finished()) {
        if (task->succeeded()) ++result.autonomy_successes;
        event(t, "autonomy",
              task->succeeded() ? "finished: inserted" : "failed: " + task->failureReason());
        task.reset();
        tool.reset(references.T_W_Ed);
      }
    } else {
      Eigen::Vector3d v = R_W_F * cmd.linear * config.limits.linear_speed_m_s;
      Eigen::Vector3d w = R_W_F * cmd.angular * config.limits.angular_speed_rad_s;
      if (snap.hole.status == TargetStatus::kTracking) {
        // The hole's axis from the box's top face when the box is tracked (as the autonomy
        // does): many tags give a better normal than one ellipse.
        last_hole = snap.hole.T_W;
        if (snap.box.status == TargetStatus::kTracking) {
          const Eigen::Vector3d z_box = snap.box.T_W.linear().col(2);
          last_hole->linear() =
              Eigen::Quaterniond::FromTwoVectors(last_hole->linear().col(2), z_box)
                  .toRotationMatrix() *
              last_hole->linear();
        }
        last_hole_t = t;
      }
      // The peg hides the mouth from both cameras once it is in: the last estimate stands.
      if (last_hole && t - last_hole_t > kHoleMemoryS) last_hole.reset();
      if (cmd.motion_enabled && last_hole) {
        fixture =
            virtualFixture(config.fixture, T_W_E.translation(), tool.pose().linear(), *last_hole);
        v += fixture.v_W;
        w += fixture.w_W;
      }
      tool.step(dt, v, w);
      tool.limitLead(T_W_E.translation(), config.limits.max_lead_m);
      tool.writeTo(references);
      // In contact the disturbance observer must not compensate the push away: near the hole's
      // mouth, or wherever the reference leads the believed tip by more than a free motion
      // lags (a surface holds the tip).
      const double lead = (tool.pose().translation() - T_W_E.translation()).norm();
      references.contact = (fixture.active && fixture.height_m < 0.01) || lead > kContactLeadM;
    }

    // Task 2: the optimizer's target, or the operator's stick.
    if (cmd.operator_has_yaw != operator_had_yaw) {
      event(t, "yaw",
            cmd.operator_has_yaw ? "taken by the operator" : "given to the FoV optimizer");
      if (cmd.operator_has_yaw) {
        const ShapedReference y = yaw_gen.current();
        operator_yaw = {y.position, y.rate, 0.0};
      } else {
        VectorN q_hold = state.q;
        q_hold[0] = operator_yaw.position;
        yaw_gen.reset(q_hold);
        applied_fov_version = -1;  // the optimizer's next target applies at once
      }
      operator_had_yaw = cmd.operator_has_yaw;
    }
    double yaw_target = yaw_gen.target();
    if (cmd.operator_has_yaw) {
      operator_yaw.step(dt, cmd.yaw_stick * config.limits.yaw_rate_rad_s, config.limits, yaw_range);
      references.yaw_d = operator_yaw.position;
      references.yaw_rate_d = operator_yaw.rate;
      references.yaw_accel_d = operator_yaw.accel;
      yaw_target = operator_yaw.position;
    } else {
      if (fov_config && snap.fov_planned && snap.version != applied_fov_version &&
          snap.fov_target_rad != applied_fov_target) {
        yaw_gen.setTarget(snap.fov_target_rad, state.q);
        applied_fov_target = snap.fov_target_rad;
      }
      applied_fov_version = snap.version;
      const ShapedReference y = k == 0 ? yaw_gen.current() : yaw_gen.advance(dt);
      references.yaw_d = y.position;
      references.yaw_rate_d = y.rate;
      references.yaw_accel_d = y.accel;
      yaw_target = yaw_gen.target();
    }

    controller.step(state, references, command);
    robot.write(command);

    // The truth, for the log, the stops and the summary.
    forwardKinematics(truth, truth_data, sim.trueQ());
    const Eigen::Isometry3d T_W_E_true = trueTilt() * framePose(truth, truth_data, truth.ee_frame);
    const Eigen::Vector3d p_tip = T_W_E_true.translation();
    tip_speed = k == 0 ? 0.0 : 0.9 * tip_speed + 0.1 * (p_tip - p_tip_prev).norm() / dt;
    p_tip_prev = p_tip;
    const Eigen::Vector3d z_H = T_W_H_true.linear().col(2);
    const double depth_true = -(p_tip - T_W_H_true.translation()).dot(z_H);
    contact_force = sim.contactWrenchOnBody(peg_body).force_W.norm();
    result.peak_contact_force_N = std::max(result.peak_contact_force_N, contact_force);
    result.max_depth_m = std::max(result.max_depth_m, depth_true);
    result.final_depth_m = depth_true;

    // Smooth stops: from the moment the operator's motion is disabled until tool and tip rest.
    const bool enabled = cmd.motion_enabled && !task;
    if (was_enabled && !enabled && !task && !cmd.autonomy_pressed) {
      ActiveStop s;
      s.event.t = t;
      s.event.cause = stopCause(cmd.status);
      s.event.speed_m_s = tool.linearVelocity().norm();
      s.p_ref0 = tool.pose().translation();
      s.p_tip0 = p_tip;
      stop = s;
      event(t, "stop", s.event.cause);
    }
    if (stop) {
      stop->event.reference_travel_m = (tool.pose().translation() - stop->p_ref0).norm();
      stop->event.tip_travel_m = std::max(stop->event.tip_travel_m, (p_tip - stop->p_tip0).norm());
      if (enabled || task) {
        result.stops.push_back(stop->event);  // motion resumed before rest: rest_after_s = -1
        stop.reset();
      } else if (tool.atRest() && tip_speed < 1e-3 && t - stop->event.t > 0.05) {
        stop->event.rest_after_s = t - stop->event.t;
        result.stops.push_back(stop->event);
        stop.reset();
      }
    }
    was_enabled = enabled;

    // Exposures at the camera rate, from the true state now (mid-exposure).
    if (k == next_exposure_step) {
      Exposure e;
      e.t = t;
      e.t_ns = t_ns;
      e.q_true = sim.trueQ();
      e.q_meas = state.q;
      e.qd0_true = sim.trueQd()[0];
      e.T_W_root_true = trueTilt();
      e.tilt_belief = tilt;
      e.tilt_valid = use_imu && state.imu.valid;
      e.operator_has_yaw = cmd.operator_has_yaw;
      e.R_W_F = R_W_F;
      e.p_W_E = T_W_E.translation();
      ConsoleStatus& c = e.console;
      c.mission_state = task ? mission::toString(task->state()) : "operator";
      c.control = task ? "autonomy" : "operator";
      c.yaw_source = cmd.operator_has_yaw ? "operator" : (fov_config ? "fov" : "held");
      c.twist_frame = fov::toString(cmd.frame);
      c.input_status = toString(cmd.status);
      c.deadman = cmd.deadman;
      c.fixture_active = fixture.active;
      c.yaw_rad = state.q[0];
      c.yaw_target_rad = yaw_target;
      c.ee_W = T_W_E.translation();
      c.ee_speed_m_s = tool.linearVelocity().norm();
      c.depth_m = depth_true;
      c.contact_N = contact_force;
      c.worst_period_ms = result.worst_control_period_s * 1e3;
      c.late_periods = result.late_periods;
      if (options.realtime) {
        worker.submit(e);
      } else {
        pending.emplace_back(k + latency_steps, e);
      }
      ++exposure_index;
      ++result.exposures;
      next_exposure_step = std::lround(exposure_index * camera_period / dt);
    }
    while (!options.realtime && !pending.empty() && pending.front().first <= k) {
      worker.process(pending.front().second);
      pending.pop_front();
    }

    if (log && (log_counter++ % robot_spec.log_decimation) == 0) {
      const StickImageDirections d =
          stickImageDirections(cam0_belief, T_W_C0, T_W_E.translation(), R_W_F);
      if (d.valid) {
        ++result.stick_samples;
        result.stick_angle_min_deg = std::min(result.stick_angle_min_deg, d.angle_deg);
        result.stick_angle_max_deg = std::max(result.stick_angle_max_deg, d.angle_deg);
        if (d.mirrored) ++result.stick_mirrored_samples;
      }
      const Eigen::Vector3d pd = references.T_W_Ed.translation();
      char row[640];
      std::snprintf(
          row, sizeof(row),
          "%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,"
          "%.6f,%.3f,%.4f,%.3f,%d,%s\n",
          t, p_tip.x(), p_tip.y(), p_tip.z(), pd.x(), pd.y(), pd.z(), sim.trueQ()[0],
          references.yaw_d, yaw_target, static_cast<int>(cmd.status), cmd.deadman ? 1 : 0,
          cmd.motion_enabled ? 1 : 0, task ? 1 : 0, cmd.operator_has_yaw ? 1 : 0,
          static_cast<int>(cmd.frame), fixture.active ? 1 : 0,
          snap.box.status == TargetStatus::kTracking ? 1 : 0,
          snap.hole.status == TargetStatus::kTracking ? 1 : 0, snap.cam0_hole ? 1 : 0, depth_true,
          contact_force,
          periods > 0 ? 1e3 * std::chrono::duration<double>(Clock::now() - last_tick).count() : 0.0,
          d.valid ? d.angle_deg : std::nan(""), d.mirrored ? 1 : 0,
          task ? mission::toString(task->state()) : "operator");
      log << row;
    }

    robot.advance();
    result.worst_control_compute_s = std::max(result.worst_control_compute_s, since(c0));
    if (!sim.healthy()) {
      result.notes.push_back("the simulated state became non-finite at t = " + std::to_string(t) +
                             " s; the session stopped");
      break;
    }
    if (options.end_when_input_lost && lost_at >= 0.0 && t - lost_at > 1.0 && !stop && !task) break;
    if (options.progress && (k & 255) == 0 && since(last_progress) >= 1.0) {
      last_progress = Clock::now();
      char line[200];
      std::snprintf(line, sizeof(line), "%s, %s, input %s, yaw %.1f deg, depth %.1f mm",
                    task ? "autonomy" : "operator",
                    cmd.operator_has_yaw ? "operator yaw" : "fov yaw", toString(cmd.status),
                    state.q[0] * 180.0 / M_PI, depth_true * 1e3);
      options.progress(t, line);
    }
  }
  // The session's end is not the device's: the replay keeps the input to the last period.
  if (input_record && last_live_input_t > recorded_t) {
    writeInputRow(input_record, last_live_input_t, last_input);
  }
  worker.stop();
  if (options.realtime) {
    sched_param sp{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  }
  if (stop) result.stops.push_back(stop->event);

  const WorkerCounts counts = worker.counts();
  result.sim_time_s = sim.time();
  result.wall_time_s = since(wall_start);
  result.mean_control_period_s = periods > 0 ? sum_period / periods : 0.0;
  result.exposures_dropped = counts.dropped;
  result.camera_frames[0] = counts.frames[0];
  result.camera_frames[1] = counts.frames[1];
  result.cam0_hole_frames = counts.cam0_hole_accepted;
  result.cam0_frames_without_hole = counts.cam0_without_hole;
  result.cam0_frames_above_mouth = counts.cam0_above_mouth;
  result.cam0_frames_above_mouth_without_hole = counts.cam0_without_hole_above_mouth;
  result.cam1_hole_frames = counts.cam1_hole_accepted;
  result.false_hole_frames = counts.false_holes;
  result.yaw_target_changes = snap.fov_target_changes;
  result.hole_depth_m = scene.hole_depth_m;
  result.inserted = result.max_depth_m >= 0.9 * scene.hole_depth_m;
  if (counts.joint_states_dropped > 0) {
    result.notes.push_back(std::to_string(counts.joint_states_dropped) +
                           " joint states did not fit the camera thread's ring");
  }
  event(result.sim_time_s, "end", "");

  if (!options.out_dir.empty()) {
    nlohmann::json j;
    j["mission"] = mission.source_file;
    j["input"] = options.input->describe();
    j["realtime"] = result.realtime;
    j["fov_enabled"] = mission.fov.enabled;
    j["twist_frame_at_start"] = fov::toString(config.twist_frame);
    j["sim_time_s"] = result.sim_time_s;
    j["wall_time_s"] = result.wall_time_s;
    j["timing"] = {{"worst_control_period_ms", result.worst_control_period_s * 1e3},
                   {"mean_control_period_ms", result.mean_control_period_s * 1e3},
                   {"late_periods", result.late_periods},
                   {"worst_control_compute_ms", result.worst_control_compute_s * 1e3}};
    j["exposures"] = result.exposures;
    j["exposures_dropped"] = result.exposures_dropped;
    j["camera_frames"] = {result.camera_frames[0], result.camera_frames[1]};
    j["cam0_hole_frames"] = result.cam0_hole_frames;
    j["cam0_frames_without_hole"] = result.cam0_frames_without_hole;
    j["cam0_frames_above_mouth"] = result.cam0_frames_above_mouth;
    j["cam0_frames_above_mouth_without_hole"] = result.cam0_frames_above_mouth_without_hole;
    j["cam1_hole_frames"] = result.cam1_hole_frames;
    j["false_hole_frames"] = result.false_hole_frames;
    j["yaw_target_changes"] = result.yaw_target_changes;
    j["max_depth_m"] = result.max_depth_m;
    j["final_depth_m"] = result.final_depth_m;
    j["hole_depth_m"] = result.hole_depth_m;
    j["inserted"] = result.inserted;
    j["peak_contact_force_N"] = result.peak_contact_force_N;
    j["autonomy"] = {{"runs", result.autonomy_runs}, {"successes", result.autonomy_successes}};
    j["stick_image_directions"] = {{"samples", result.stick_samples},
                                   {"angle_min_deg", result.stick_angle_min_deg},
                                   {"angle_max_deg", result.stick_angle_max_deg},
                                   {"mirrored_samples", result.stick_mirrored_samples}};
    nlohmann::json stops = nlohmann::json::array();
    for (const StopEvent& s : result.stops) {
      stops.push_back({{"t", s.t},
                       {"cause", s.cause},
                       {"speed_m_s", s.speed_m_s},
                       {"reference_travel_m", s.reference_travel_m},
                       {"tip_travel_m", s.tip_travel_m},
                       {"rest_after_s", s.rest_after_s}});
    }
    j["stops"] = stops;
    j["notes"] = result.notes;
    result.summary_path = (out / "summary.json").string();
    std::ofstream summary(result.summary_path);
    if (!summary) throw Error(result.summary_path, "cannot write the summary");
    summary << j.dump(2) << '\n';
  }
  return result;
}

}  // namespace samfov::teleop
