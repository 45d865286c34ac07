#include "samfov/mission/mission_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "samfov/core/error.hpp"
#include "samfov/fov/fov_config.hpp"
#include "samfov/fov/yaw_planner.hpp"
#include "samfov/mission/camera_rig.hpp"
#include "samfov/mission/closed_loop_runner.hpp"
#include "samfov/mission/loop_recorder.hpp"
#include "samfov/mission/loop_setup.hpp"
#include "samfov/mission/mission_video.hpp"
#include "samfov/mission/run_log.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/perception/hole_detector.hpp"
#include "samfov/perception/target_tracker.hpp"
#include "samfov/perception/tracked_detector.hpp"
#include "samfov/render/scene_renderer.hpp"
#include "samfov/sim/fault_injector.hpp"

namespace samfov::mission {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kFalseHoleM = 0.010;  // a reported hole farther than this from the truth

double since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// A frame exposed but not yet delivered (sensor latency).
struct PendingFrame {
  int camera = 0;
  long deliver_step = 0;
  std::int64_t exposure_ns = 0;
  std::unique_ptr<RenderResult> image;  // from the pool: buffers are reused frame to frame
  Eigen::Isometry3d T_W_C_true = Eigen::Isometry3d::Identity();
  /// The IMU's tilt at the exposure (the joint states are interpolated there too).
  Eigen::Isometry3d tilt_belief = Eigen::Isometry3d::Identity();
};

class CsvLog {
 public:
  explicit CsvLog(const std::string& path) : out_(path) {
    if (!out_) throw Error(path, "cannot open the log for writing");
  }
  void header(const std::vector<std::string>& columns) {
    for (std::size_t i = 0; i < columns.size(); ++i) out_ << (i ? "," : "") << columns[i];
    out_ << '\n';
  }
  void row(const std::vector<double>& values, const std::string& state) {
    char buffer[32];
    for (std::size_t i = 0; i < values.size(); ++i) {
      std::snprintf(buffer, sizeof(buffer), "%.9g", values[i]);
      out_ << (i ? "," : "") << buffer;
    }
    out_ << ',' << state << '\n';
    ++rows_;
  }
  int rows() const { return rows_; }

 private:
  std::ofstream out_;
  int rows_ = 0;
};

std::vector<std::string> logColumns() {
  // t .. yaw_target: the columns (and units) of `samfov sim`'s log.csv, shared on purpose.
  std::vector<std::string> c = RunLogWriter::columns();
  c.resize(
      static_cast<std::size_t>(std::find(c.begin(), c.end(), "yaw_target [rad]") - c.begin() + 1));
  for (const char* s :
       {"contact_force [N]", "contact_force_z [N]", "axial_force_est [N]", "depth_true [m]",
        "depth_believed [m]", "box_tracked [0/1]", "hole_tracked [0/1]", "box_error [m]",
        "hole_error [m]", "cam0_tags [n]", "cam0_hole [0/1]", "cam1_hole [0/1]", "fov_score [-]",
        "fov_visible [n]", "platform_roll [rad]", "platform_pitch [rad]", "state_index [-]"}) {
    c.push_back(s);
  }
  c.push_back("state");
  return c;
}

}  // namespace

MissionResult runMission(const MissionSpec& mission, const MissionRunOptions& options) {
  const Clock::time_point wall_start = Clock::now();
  MissionResult result;
  const Scenario& robot_spec = mission.robot;
  const std::string where = mission.source_file.empty() ? "mission" : mission.source_file;
  const std::string urdf = !options.urdf_path.empty()      ? options.urdf_path
                           : !robot_spec.urdf_path.empty() ? robot_spec.urdf_path
                                                           : defaultUrdfPath();
  const RobotModel truth = loadUrdf(urdf);
  checkInitialState(robot_spec, truth, where);
  const Scene scene = loadScene(mission.scene_path);
  const RobotModel belief_model = perturbModel(truth, robot_spec.model_error);
  ControllerGains gains = scenarioGains(robot_spec, options.gains_path, result.notes);

  // The truth: simulator with the scene's colliders.
  const SimParams sim_params = simParams(robot_spec);
  BulletSimulator sim(truth, sim_params);
  sim.addStaticScene(scene);
  sim.reset(robot_spec.initial_q);
  matchGainsToTruth(robot_spec, sim, gains);
  const bool suspended = sim_params.suspension.enabled;
  const bool use_imu = suspended && gains.platform.use_imu;
  // Faults (scenario key `faults`) sit between the loop and the truth.
  FaultInjector faulty(sim, truth, robot_spec.faults);
  RobotInterface& robot = robot_spec.faults.empty() ? static_cast<RobotInterface&>(sim) : faulty;
  const double dt = robot.period();

  // Cameras: truth renders, belief perceives.
  std::vector<CameraRig> rigs = makeCameraRigs(mission, truth, scene);
  SceneRenderer renderer(truth, scene);
  // With the scene, the tracker gates the hole on the box (never a hole inconsistent with it).
  TargetTracker tracker(belief_model, {rigs[0].belief, rigs[1].belief}, scene);

  // The FoV optimizer on cam0's belief; without it the yaw is held.
  const std::string fov_config_path =
      mission.fov.config_path.empty() ? fov::defaultFovConfigPath() : mission.fov.config_path;
  std::unique_ptr<fov::FovYawPlanner> planner;
  if (mission.fov.enabled) {
    planner = std::make_unique<fov::FovYawPlanner>(belief_model, rigs[0].belief,
                                                   fov::loadFovConfig(fov_config_path),
                                                   gains.shaper, mission.fov.rate_hz);
    planner->reset(robot_spec.initial_q);
  }
  YawReferenceGenerator held_yaw(belief_model, gains.shaper);
  held_yaw.reset(robot_spec.initial_q);
  YawReferenceGenerator& yaw_gen = planner ? planner->generator() : held_yaw;

  ControllerAdapter controller(robot_spec.controller, belief_model, gains, robot_spec.mode, dt);
  controller.reset(robot.read());
  RobotData belief_data, truth_data;

  // The believed tool pose (own kinematics of the measured q, turned by the IMU's tilt).
  const auto believedTilt = [&](const RobotState& s) {
    return use_imu ? tiltTransform(s.imu.roll, s.imu.pitch, gains.platform.p_W_S)
                   : Eigen::Isometry3d::Identity();
  };
  const auto trueTilt = [&]() {
    const PlatformTiltState tilt = sim.platformTilt();
    return suspended ? tiltTransform(tilt.roll, tilt.pitch, sim.suspensionPoint())
                     : Eigen::Isometry3d::Identity();
  };
  RobotState state = robot.read();
  forwardKinematics(belief_model, belief_data, state.q);
  const Eigen::Isometry3d T_W_E0 =
      believedTilt(state) * framePose(belief_model, belief_data, belief_model.ee_frame);
  TaskReferences references;
  references.T_W_Ed = T_W_E0;
  references.yaw_d = robot_spec.initial_q[0];
  PegInHoleTask task(mission, gains.ee.K_P.z(), scene.hole_depth_m, scene.hole_diameter_m, T_W_E0);

  // The run folder.
  std::unique_ptr<CsvLog> log;
  std::ofstream events_out;
  std::unique_ptr<MissionVideo> video;
  const std::filesystem::path out(options.out_dir);
  if (!options.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) throw Error(options.out_dir, "cannot create the run folder: " + ec.message());
    log = std::make_unique<CsvLog>((out / "log.csv").string());
    log->header(logColumns());
    events_out.open(out / "events.jsonl");
    if (options.video && mission.video) {
      video = std::make_unique<MissionVideo>((out / "run.mp4").string(),
                                             mission.camera_rate_hz / mission.video_every);
    }
  }
  // --record: the images perception gets, the measured joints and the truth (loop_recorder.hpp).
  std::unique_ptr<LoopRecorder> recorder;
  if (!options.record.dir.empty()) {
    recorder = std::make_unique<LoopRecorder>(
        options.record, std::vector<CameraModel>{rigs[0].belief, rigs[1].belief},
        std::vector<CameraModel>{rigs[0].truth, rigs[1].truth}, mission.camera_rate_hz, scene,
        use_imu);
  }
  const CameraModel external_cam = makePinholeCamera(640, 480, 60.0 * M_PI / 180.0);
  const Eigen::Vector3d eye(1.9, -1.7, 1.5), look(0.3, 0.0, 0.7);
  Eigen::Isometry3d T_W_ext = Eigen::Isometry3d::Identity();
  {
    const Eigen::Vector3d z = (look - eye).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    T_W_ext.linear() << x, z.cross(x), z;
    T_W_ext.translation() = eye;
  }

  const long steps = std::lround(mission.timeout_s / dt) + std::lround(2.0 / dt);
  const double camera_period = 1.0 / mission.camera_rate_hz;
  long next_exposure_step = 0;
  int exposure_index = 0;
  std::deque<PendingFrame> pending;
  std::vector<std::unique_ptr<RenderResult>> image_pool;
  RobotCommand command;
  int cam1_hole_updates = 0;
  std::size_t calibration_faults_noted = 0;
  std::size_t events_written = 0;
  int plans_at_adjust = -1;
  double fov_score = std::numeric_limits<double>::quiet_NaN();
  int fov_visible = 0;
  double box_error = std::numeric_limits<double>::quiet_NaN();
  double hole_error = std::numeric_limits<double>::quiet_NaN();
  bool insert_errors_taken = false;
  result.box_error_at_insert_m = std::numeric_limits<double>::quiet_NaN();
  result.hole_error_at_insert_m = std::numeric_limits<double>::quiet_NaN();
  result.insertion_lateral_error_m = std::numeric_limits<double>::quiet_NaN();
  double contact_force = 0.0, contact_force_z = 0.0;
  const Eigen::Isometry3d T_W_H_true = scene.T_W_H();
  const int peg_body = truth.frames[truth.ee_frame].body;
  Clock::time_point last_progress = wall_start;
  double finished_at = -1.0;
  bool sim_failed = false;
  StageTimes& st = result.stages;
  RenderResult external_image;
  std::vector<std::uint8_t> last_cam0_rgb;
  int last_cam0_w = 0, last_cam0_h = 0;
  long log_counter = 0;
  std::map<int, long> status_counts;  // controller status per control period

  for (long k = 0; k < steps; ++k) {
    const double t = k * dt;
    const std::int64_t t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    state = robot.read();
    tracker.addJointState(t_ns, state.q);
    if (recorder) recorder->addJointState(t_ns, state);

    // Expose both cameras from the true state (mid-exposure is now).
    if (k == next_exposure_step) {
      const Clock::time_point r0 = Clock::now();
      const VectorN& q_true = sim.trueQ();
      const Eigen::Isometry3d T_W_root = trueTilt();
      for (int i = 0; i < 2; ++i) {
        CameraRig& rig = rigs[static_cast<std::size_t>(i)];
        const CameraFaultEffect fault = cameraFaultAt(mission.camera_faults, i, t, camera_period);
        if (fault.any()) ++result.camera_fault_frames;
        if (fault.drop) continue;  // lost before perception: nothing arrives
        PendingFrame frame;
        frame.camera = i;
        // What the robot believes the exposure time is, and when the frame arrives.
        frame.exposure_ns =
            t_ns + static_cast<std::int64_t>(std::llround(fault.timestamp_offset_s * 1e9));
        frame.deliver_step = k + std::lround((rig.spec.latency_s + fault.extra_latency_s) / dt);
        frame.T_W_C_true =
            T_W_root * cameraPoseInWorld(truth, truth_data, q_true, rig.truth) * fault.T_C_Cfault;
        frame.tilt_belief = believedTilt(state);
        RenderOptions ro = loopRenderOptions();
        ro.supersample = rig.spec.supersample;
        ro.T_W_robot = T_W_root;
        ro.want_rgb = video != nullptr;  // perception uses the grey image
        ro.noise_std = rig.spec.noise_std;
        ro.seed = mission.seed * 1000003ULL + static_cast<std::uint64_t>(exposure_index) * 2 +
                  static_cast<std::uint64_t>(i);
        // The image moves with the platform's yaw rate during the exposure (cam0); cam1's
        // tool moves slowly.
        if (i == 0)
          ro.motion_blur_px = std::abs(sim.trueQd()[0]) * rig.spec.exposure_s * rig.truth.fx;
        if (image_pool.empty()) image_pool.push_back(std::make_unique<RenderResult>());
        frame.image = std::move(image_pool.back());
        image_pool.pop_back();
        renderer.render(rig.truth, frame.T_W_C_true, q_true, ro, frame.image.get());
        if (fault.corrupt) {
          corruptImage(frame.image->gray.data(), frame.image->width, frame.image->height, ro.seed);
        }
        if (recorder) {
          recorder->addImage(exposure_index, t_ns, static_cast<std::size_t>(i), *frame.image,
                             frame.T_W_C_true, sim.platformTilt().roll, sim.platformTilt().pitch);
        }
        // In delivery order: a late frame lets later ones pass it (out of order).
        auto at = pending.end();
        while (at != pending.begin() && std::prev(at)->deliver_step > frame.deliver_step) --at;
        pending.insert(at, std::move(frame));
      }
      ++exposure_index;
      next_exposure_step = std::lround(exposure_index * camera_period / dt);
      st.rendering += since(r0);
    }

    // Deliver frames whose latency has passed: perception and the tracker.
    while (!pending.empty() && pending.front().deliver_step <= k) {
      const Clock::time_point p0 = Clock::now();
      PendingFrame frame = std::move(pending.front());
      pending.pop_front();
      CameraRig& rig = rigs[static_cast<std::size_t>(frame.camera)];
      const GrayImageView view{frame.image->gray.data(), frame.image->width, frame.image->height,
                               frame.image->width};
      // cam1 looks along the tool: its view localises the hole only once the tool heads for
      // the estimate (approach on); before, cam0 alone localises.
      const bool fuse = frame.camera == 0 || task.state() == MissionState::kApproach ||
                        task.state() == MissionState::kAlign ||
                        task.state() == MissionState::kInsert;
      const FrameFusion fusion =
          perceiveFrame(rig, frame.camera, scene, tracker, view, frame.exposure_ns,
                        frame.tilt_belief, use_imu && state.imu.valid, fuse);
      // A hole reported far from the truth is a false target (counted, never hidden).
      rig.hole_false = false;
      if (rig.hole.found) {
        const Eigen::Vector3d p_true_C = frame.T_W_C_true.inverse() * T_W_H_true.translation();
        rig.hole_false = (rig.hole.center_C - p_true_C).norm() > kFalseHoleM;
        if (rig.hole_false) ++result.false_hole_frames;
      }
      // A broken calibration the tracker found: said in the notes, with the figures.
      for (; calibration_faults_noted < tracker.calibrationFaults().size();
           ++calibration_faults_noted) {
        const CalibrationFault& f = tracker.calibrationFaults()[calibration_faults_noted];
        const std::string& a = rigs[static_cast<std::size_t>(f.measured_by)].name;
        const std::string& b = rigs[static_cast<std::size_t>(f.track_of)].name;
        char line[240];
        if (f.suspect >= 0) {
          const std::string& s = rigs[static_cast<std::size_t>(f.suspect)].name;
          const std::string& o = f.suspect == f.measured_by ? b : a;
          std::snprintf(line, sizeof(line),
                        "%s's calibration looks broken: its %s estimate disagrees with %s's by "
                        "%.1f mm (t = %.2f s); %s is no longer fused",
                        s.c_str(), f.hole ? "hole" : "box", o.c_str(), f.disagreement_m * 1e3, t,
                        s.c_str());
        } else {
          std::snprintf(line, sizeof(line),
                        "%s's and %s's %s estimates disagree by %.1f mm (t = %.2f s), but "
                        "neither calibration can be named broken",
                        a.c_str(), b.c_str(), f.hole ? "hole" : "box", f.disagreement_m * 1e3, t);
        }
        result.notes.push_back(line);
      }
      if (fusion.fused) {
        ++result.frame_results[std::string("box_") + toString(fusion.results.first)];
        ++result.frame_results[std::string("hole_") + toString(fusion.results.second)];
        if (frame.camera == 1 && fusion.hole_accepted) ++cam1_hole_updates;
        if (frame.camera == 0 && fusion.hole_accepted) ++result.hole_seen_cam0_frames;
      }
      ++result.camera_frames;
      st.perception += since(p0);

      // Errors of the estimates against the truth, at this time.
      const TargetEstimate box_now = tracker.box(t_ns), hole_now = tracker.hole(t_ns);
      box_error = box_now.status == TargetStatus::kTracking
                      ? (box_now.T_W.translation() - scene.T_W_O.translation()).norm()
                      : std::numeric_limits<double>::quiet_NaN();
      hole_error = hole_now.status == TargetStatus::kTracking
                       ? (hole_now.T_W.translation() - T_W_H_true.translation()).norm()
                       : std::numeric_limits<double>::quiet_NaN();

      if (video && frame.camera == 1 && (exposure_index - 1) % mission.video_every == 0) {
        const Clock::time_point v0 = Clock::now();
        RenderOptions ro = loopRenderOptions();
        ro.T_W_robot = trueTilt();
        renderer.render(external_cam, T_W_ext, sim.trueQ(), ro, &external_image);
        const RenderResult& ext = external_image;
        std::vector<VideoPanel> panels(3);
        // cam0 is the previous pending frame's image: re-render is avoided by keeping it.
        for (int i = 0; i < 2; ++i) {
          VideoPanel& p = panels[static_cast<std::size_t>(i)];
          const CameraRig& r = rigs[static_cast<std::size_t>(i)];
          for (const TagDetection& d : r.tags) {
            std::array<Eigen::Vector2d, 4> quad;
            for (int c = 0; c < 4; ++c)
              quad[static_cast<std::size_t>(c)] = d.corners[static_cast<std::size_t>(c)];
            p.tag_quads.push_back(quad);
          }
          if (r.hole.found) p.hole_detection = ellipsePoints(r.hole.ellipse);
          Eigen::Isometry3d T_W_C;
          if (hole_now.status == TargetStatus::kTracking &&
              tracker.cameraPoseAt(i, frame.exposure_ns, &T_W_C)) {
            p.hole_estimate = projectedRim(r.belief, believedTilt(state) * T_W_C, hole_now.T_W,
                                           scene.hole_diameter_m);
          }
        }
        panels[0].title = "cam0";
        panels[1].title = "cam1";
        panels[2] = VideoPanel{ext.width, ext.height, &ext.rgb, {}, {}, {}, "external"};
        panels[0].rgb = last_cam0_rgb.empty() ? nullptr : &last_cam0_rgb;
        panels[0].width = last_cam0_w;
        panels[0].height = last_cam0_h;
        panels[1].rgb = &frame.image->rgb;
        panels[1].width = frame.image->width;
        panels[1].height = frame.image->height;
        char line1[160], line2[160];
        std::snprintf(line1, sizeof(line1), "t %.2f s   state %s   yaw %.1f deg -> %.1f deg", t,
                      toString(task.state()), state.q[0] * 180.0 / M_PI,
                      yaw_gen.target() * 180.0 / M_PI);
        std::snprintf(line2, sizeof(line2),
                      "FoV score %.2f (%d features visible)   depth %.1f mm   contact %.1f N",
                      fov_score, fov_visible, task.believedDepth() * 1e3, contact_force);
        video->add(panels, {line1, line2});
        st.mission += since(v0);
      }
      if (frame.camera == 0 && video) {
        last_cam0_rgb = frame.image->rgb;
        last_cam0_w = frame.image->width;
        last_cam0_h = frame.image->height;
      }
      image_pool.push_back(std::move(frame.image));
    }

    // The FoV optimizer on the estimates (from observe on); the expected hole from the box
    // layout stands in for the hole until the hole itself is tracked.
    const TargetEstimate box_est = tracker.box(t_ns), hole_est = tracker.hole(t_ns);
    if (planner && task.state() != MissionState::kSearch && !task.finished()) {
      const Clock::time_point f0 = Clock::now();
      fov::ViewTargets targets = fov::targetsFromEstimates(scene, box_est, hole_est);
      if (!targets.T_W_H && targets.T_W_O) targets.T_W_H = *targets.T_W_O * scene.T_O_H();
      if (!targets.empty() && planner->update(t, state.q, targets)) {
        const auto& r = planner->lastResult();
        if (r && r->status != fov::FovStatus::kNoTarget) {
          fov_score = r->view_current.score;
          fov_visible = r->view_current.visible_count;
        }
      }
      st.fov += since(f0);
    }
    if (task.state() == MissionState::kFovAdjust && plans_at_adjust < 0) {
      plans_at_adjust = planner ? planner->plans() : 0;
    }
    // search: sweep the followable range until something is tracked.
    if (task.state() == MissionState::kSearch) {
      const YawRange range =
          followableYawRange(belief_model, state.q, gains.shaper.joint_limit_margin_rad);
      const double target = yaw_gen.target();
      if (std::abs(target - range.upper) > 1e-3 && std::abs(target - range.lower) > 1e-3) {
        yaw_gen.setTarget(range.upper, state.q);
      } else if (yaw_gen.shaper().atRest()) {
        yaw_gen.setTarget(std::abs(target - range.upper) <= 1e-3 ? range.lower : range.upper,
                          state.q);
      }
    }

    // The task.
    const Clock::time_point m0 = Clock::now();
    forwardKinematics(belief_model, belief_data, state.q);
    MissionInputs in;
    in.t = t;
    in.T_W_E = believedTilt(state) * framePose(belief_model, belief_data, belief_model.ee_frame);
    in.box = box_est;
    in.hole = hole_est;
    in.cam1_hole_updates = cam1_hole_updates;
    in.yaw_settled =
        yaw_gen.shaper().atRest() && std::abs(state.q[0] - yaw_gen.target()) < 2.0 * M_PI / 180.0;
    in.fov_planned = !planner || (plans_at_adjust >= 0 && planner->plans() > plans_at_adjust);
    const MissionState before = task.state();
    task.update(in, references);
    // Leaving search: stop the sweep where it is (without the FoV optimizer the yaw is then
    // held; with it, the planner takes over).
    if (before == MissionState::kSearch && task.state() != MissionState::kSearch) {
      yaw_gen.setTarget(yaw_gen.current().position, state.q);
    }
    if (before != MissionState::kInsert && task.state() == MissionState::kInsert &&
        !insert_errors_taken) {
      insert_errors_taken = true;
      result.box_error_at_insert_m = box_error;
      result.hole_error_at_insert_m = hole_error;
      const Eigen::Vector3d d = task.insertionFrame().translation() - T_W_H_true.translation();
      const Eigen::Vector3d axis = T_W_H_true.linear().col(2);
      result.insertion_lateral_error_m = (d - d.dot(axis) * axis).norm();
    }
    for (; events_written < task.events().size(); ++events_written) {
      const MissionEvent& e = task.events()[events_written];
      if (events_out) {
        events_out << nlohmann::json{{"t", e.t},
                                     {"from", toString(e.from)},
                                     {"to", toString(e.to)},
                                     {"reason", e.reason}}
                          .dump()
                   << '\n';
      }
    }
    st.mission += since(m0);

    // Task 2 and the controller.
    const ShapedReference yaw = k == 0 ? yaw_gen.current() : yaw_gen.advance(dt);
    references.yaw_d = yaw.position;
    references.yaw_rate_d = yaw.rate;
    references.yaw_accel_d = yaw.accel;
    const Clock::time_point c0 = Clock::now();
    const ControlStatus status = controller.step(state, references, command);
    robot.write(command);
    st.control += since(c0);
    ++status_counts[static_cast<int>(status)];

    // The truth, for the log and the summary.
    forwardKinematics(truth, truth_data, sim.trueQ());
    const Eigen::Isometry3d T_W_E_true = trueTilt() * framePose(truth, truth_data, truth.ee_frame);
    const Eigen::Vector3d z_H = T_W_H_true.linear().col(2);
    const double depth_true = -(T_W_E_true.translation() - T_W_H_true.translation()).dot(z_H);
    const ContactWrench wrench = sim.contactWrenchOnBody(peg_body);
    contact_force = wrench.force_W.norm();
    contact_force_z = wrench.force_W.z();
    result.peak_contact_force_N = std::max(result.peak_contact_force_N, contact_force);
    result.max_depth_m = std::max(result.max_depth_m, depth_true);
    result.final_depth_m = depth_true;
    if (task.succeeded() && result.inserted_depth_m < 0.0) result.inserted_depth_m = depth_true;
    if (log && (log_counter++ % robot_spec.log_decimation) == 0) {
      std::vector<double> v{t};
      for (int i = 0; i < kDof; ++i) v.push_back(sim.trueQ()[i]);
      for (int i = 0; i < kDof; ++i) v.push_back(sim.trueQd()[i]);
      for (int i = 0; i < kDof; ++i) v.push_back(command.tau[i]);
      const Eigen::Quaterniond qe(T_W_E_true.linear()), qd(references.T_W_Ed.linear());
      const Eigen::Vector3d pe = T_W_E_true.translation(), pd = references.T_W_Ed.translation();
      v.insert(v.end(), {pe.x(), pe.y(), pe.z(), qe.w(), qe.x(), qe.y(), qe.z()});
      v.insert(v.end(), {pd.x(), pd.y(), pd.z(), qd.w(), qd.x(), qd.y(), qd.z()});
      v.insert(v.end(),
               {references.yaw_d, yaw_gen.target(), contact_force, contact_force_z,
                task.axialForceEstimate(), depth_true, task.believedDepth(),
                box_est.status == TargetStatus::kTracking ? 1.0 : 0.0,
                hole_est.status == TargetStatus::kTracking ? 1.0 : 0.0, box_error, hole_error,
                static_cast<double>(rigs[0].tags.size()), rigs[0].hole.found ? 1.0 : 0.0,
                rigs[1].hole.found ? 1.0 : 0.0, fov_score, static_cast<double>(fov_visible),
                sim.platformTilt().roll, sim.platformTilt().pitch,
                static_cast<double>(static_cast<int>(task.state()))});
      log->row(v, toString(task.state()));
    }

    const Clock::time_point a0 = Clock::now();
    robot.advance();
    st.physics += since(a0);
    if (!sim.healthy()) {
      sim_failed = true;
      result.notes.push_back("the simulated state became non-finite at t = " + std::to_string(t) +
                             " s; the run stopped");
      break;
    }
    if (task.finished() && finished_at < 0.0) finished_at = t;
    // After the end, hold for half a second so the log shows the robot at rest.
    if (finished_at >= 0.0 && t - finished_at > 0.5) break;
    if (options.progress && (k & 255) == 0 && since(last_progress) >= 1.0) {
      last_progress = Clock::now();
      options.progress(t, task.state(), since(wall_start));
    }
  }

  result.success = task.succeeded() && !sim_failed;
  result.final_state = task.state();
  result.failure_reason = sim_failed ? "simulation became non-finite" : task.failureReason();
  if (!task.finished() && !sim_failed) result.failure_reason = "mission did not finish";
  result.events = task.events();
  result.retries = task.retries();
  result.sim_time_s = sim.time();
  result.final_yaw_rad = sim.trueQ()[0];
  result.hole_depth_m = scene.hole_depth_m;
  result.yaw_target_changes = planner ? planner->targetChanges() : 0;
  if (video) video->close();
  if (!robot_spec.faults.empty()) result.notes.push_back(faultSummary(faulty, controller));
  if (recorder) {
    recorder->close();
    // The recorder ran inside the rendering stage; count it with the log and the video.
    st.rendering -= recorder->stats().wall_s;
    st.mission += recorder->stats().wall_s;
    result.notes.push_back(recordSummary(*recorder));
  }
  result.wall_time_s = since(wall_start);

  if (!options.out_dir.empty()) {
    nlohmann::json j;
    j["mission"] = mission.source_file;
    j["description"] = mission.description;
    j["seed"] = mission.seed;
    j["mode"] = toString(robot_spec.mode);
    j["controller"] = toString(robot_spec.controller);
    j["fov_enabled"] = mission.fov.enabled;
    j["success"] = result.success;
    j["failure_reason"] = result.failure_reason;
    j["final_state"] = toString(result.final_state);
    j["sim_time_s"] = result.sim_time_s;
    j["wall_time_s"] = result.wall_time_s;
    nlohmann::json times;
    for (int s = 0; s < kMissionStateCount; ++s) {
      const double at = task.enteredAt(static_cast<MissionState>(s));
      times[toString(static_cast<MissionState>(s))] =
          at >= 0.0 ? nlohmann::json(at) : nlohmann::json(nullptr);
    }
    j["time_to_state_s"] = times;
    j["final_depth_m"] = result.final_depth_m;
    j["max_depth_m"] = result.max_depth_m;
    j["inserted_depth_m"] = result.inserted_depth_m;
    j["hole_depth_m"] = result.hole_depth_m;
    j["depth_fraction"] = result.max_depth_m / result.hole_depth_m;
    j["peak_contact_force_N"] = result.peak_contact_force_N;
    j["retries"] = result.retries;
    j["camera_frames"] = result.camera_frames;
    j["camera_fault_frames"] = result.camera_fault_frames;
    j["frame_results"] = result.frame_results;
    j["hole_seen_cam0_frames"] = result.hole_seen_cam0_frames;
    j["false_hole_frames"] = result.false_hole_frames;
    nlohmann::json calibration = nlohmann::json::array();
    for (const CalibrationFault& f : tracker.calibrationFaults()) {
      const auto name = [&](int i) {
        return i >= 0 ? nlohmann::json(rigs[static_cast<std::size_t>(i)].name)
                      : nlohmann::json(nullptr);
      };
      calibration.push_back({{"suspect", name(f.suspect)},
                             {"measured_by", name(f.measured_by)},
                             {"track_of", name(f.track_of)},
                             {"target", f.hole ? "hole" : "box"},
                             {"disagreement_m", f.disagreement_m},
                             {"t", 1e-9 * static_cast<double>(f.detected_ns)}});
    }
    j["calibration_faults"] = calibration;
    j["yaw_target_changes"] = result.yaw_target_changes;
    j["final_yaw_deg"] = result.final_yaw_rad * 180.0 / M_PI;
    const auto num = [](double v) {
      return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
    };
    j["tracker_error_at_insert_m"] = {{"box", num(result.box_error_at_insert_m)},
                                      {"hole", num(result.hole_error_at_insert_m)}};
    j["insertion_lateral_error_m"] = num(result.insertion_lateral_error_m);
    j["stage_times_s"] = {
        {"physics", st.physics},       {"control", st.control}, {"rendering", st.rendering},
        {"perception", st.perception}, {"fov", st.fov},         {"mission_log_video", st.mission}};
    nlohmann::json ev = nlohmann::json::array();
    for (const MissionEvent& e : result.events) {
      ev.push_back(
          {{"t", e.t}, {"from", toString(e.from)}, {"to", toString(e.to)}, {"reason", e.reason}});
    }
    j["events"] = ev;
    nlohmann::json statuses;
    for (const auto& [code, count] : status_counts) statuses[statusName(code)] = count;
    j["controller_status_counts"] = statuses;
    j["notes"] = result.notes;
    j["log_rows"] = log ? log->rows() : 0;
    j["video_frames"] = video ? video->frames() : 0;
    result.summary_path = (out / "summary.json").string();
    std::ofstream summary(result.summary_path);
    if (!summary) throw Error(result.summary_path, "cannot write the summary");
    summary << j.dump(2) << '\n';
    std::error_code ec;
    if (!mission.source_file.empty()) {
      std::filesystem::copy_file(mission.source_file, out / "mission.yaml",
                                 std::filesystem::copy_options::overwrite_existing, ec);
    }
  }
  return result;
}

int runMissionPlots(const std::string& out_dir, std::string* message) {
  return runToolScript("plot_run.py", out_dir, message);
}

}  // namespace samfov::mission
