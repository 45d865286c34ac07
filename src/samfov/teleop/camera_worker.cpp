#include "samfov/teleop/camera_worker.hpp"

#include <cmath>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "samfov/fov/view_targets.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/render/scene_renderer.hpp"
#include "samfov/teleop/operator_frame.hpp"

namespace samfov::teleop {
namespace {

constexpr double kFalseHoleM = 0.010;  // as in `samfov run`
constexpr double kRadToDeg = 180.0 / M_PI;
constexpr int kStreamWidth = 640;  // the operator's view is scaled to this width
constexpr double kTimelineS = 60.0;

cv::Point px(const Eigen::Vector2d& uv) {
  return {static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y()))};
}

void polyline(cv::Mat& img, const std::vector<Eigen::Vector2d>& pts, const cv::Scalar& color,
              int thickness) {
  if (pts.size() < 2) return;
  std::vector<cv::Point> p;
  for (const Eigen::Vector2d& uv : pts) p.push_back(px(uv));
  cv::polylines(img, p, true, color, thickness, cv::LINE_AA);
}

}  // namespace

CameraWorker::CameraWorker(const RobotModel& truth, const RobotModel& belief, const Scene& scene,
                           std::vector<mission::CameraRig> rigs, std::uint64_t seed,
                           std::optional<fov::FovConfig> planner_config, const ShaperGains& shaper,
                           double fov_rate_hz, TeleopObserver* observer)
    : truth_(truth),
      belief_(belief),
      scene_(scene),
      rigs_(std::move(rigs)),
      seed_(seed),
      tracker_(belief, {rigs_[0].belief, rigs_[1].belief}, scene),
      observer_(observer) {
  if (planner_config) {
    planner_ = std::make_unique<fov::FovYawPlanner>(belief, rigs_[0].belief, *planner_config,
                                                    shaper, fov_rate_hz);
  }
  images_[0] = std::make_unique<RenderResult>();
  images_[1] = std::make_unique<RenderResult>();
}

CameraWorker::~CameraWorker() { stop(); }

void CameraWorker::pushJointState(std::int64_t t_ns, const VectorN& q) {
  JointSample s;
  s.t_ns = t_ns;
  s.q = q;
  joints_.push(s);
}

bool CameraWorker::trySnapshot(PerceptionSnapshot* out) {
  std::unique_lock<std::mutex> lock(snapshot_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return false;
  *out = snapshot_;
  return true;
}

WorkerCounts CameraWorker::counts() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  WorkerCounts c = counts_;
  c.joint_states_dropped = joints_.dropped();
  c.dropped = dropped_.load(std::memory_order_relaxed);
  return c;
}

void CameraWorker::process(const Exposure& e) {
  JointSample js;
  while (joints_.pop(&js)) tracker_.addJointState(js.t_ns, js.q);
  if (!renderer_) renderer_ = std::make_unique<SceneRenderer>(truth_, scene_);

  WorkerCounts delta;
  const Eigen::Isometry3d T_W_H_true = scene_.T_W_H();
  const RenderResult* images[2] = {nullptr, nullptr};
  int cam1_hole_updates = 0;
  for (int i = 0; i < 2; ++i) {
    mission::CameraRig& rig = rigs_[static_cast<std::size_t>(i)];
    const Eigen::Isometry3d T_W_C_true =
        e.T_W_root_true * cameraPoseInWorld(truth_, truth_data_, e.q_true, rig.truth);
    RenderOptions ro = loopRenderOptions();
    ro.supersample = rig.spec.supersample;
    ro.T_W_robot = e.T_W_root_true;
    ro.want_rgb = observer_ != nullptr;
    ro.noise_std = rig.spec.noise_std;
    ro.seed = seed_ * 1000003ULL + static_cast<std::uint64_t>(exposure_index_) * 2 +
              static_cast<std::uint64_t>(i);
    if (i == 0) ro.motion_blur_px = std::abs(e.qd0_true) * rig.spec.exposure_s * rig.truth.fx;
    RenderResult& image = *images_[i];
    renderer_->render(rig.truth, T_W_C_true, e.q_true, ro, &image);
    images[i] = &image;
    const GrayImageView view{image.gray.data(), image.width, image.height, image.width};
    const mission::FrameFusion fusion = mission::perceiveFrame(
        rig, i, scene_, tracker_, view, e.t_ns, e.tilt_belief, e.tilt_valid, true);
    rig.hole_false = false;
    if (rig.hole.found) {
      const Eigen::Vector3d p_true_C = T_W_C_true.inverse() * T_W_H_true.translation();
      rig.hole_false = (rig.hole.center_C - p_true_C).norm() > kFalseHoleM;
      if (rig.hole_false) ++delta.false_holes;
    }
    ++delta.frames[i];
    if (i == 0 && fusion.hole_accepted) ++delta.cam0_hole_accepted;
    if (i == 0 && !rig.hole.found) ++delta.cam0_without_hole;
    if (i == 0 && e.console.depth_m < 0.0) {
      ++delta.cam0_above_mouth;
      if (!rig.hole.found) ++delta.cam0_without_hole_above_mouth;
    }
    if (i == 1 && fusion.hole_accepted) ++cam1_hole_updates;
  }
  delta.cam1_hole_accepted = cam1_hole_updates;
  ++exposure_index_;

  // The view, re-planned at the optimizer's rate on the estimates (the box's layout stands in
  // for the hole until the hole itself is tracked). With the yaw in the operator's hands the
  // incumbent follows the measured yaw, so the score shown is the current view's.
  const TargetEstimate box = tracker_.box(e.t_ns), hole = tracker_.hole(e.t_ns);
  if (planner_) {
    fov::ViewTargets targets = fov::targetsFromEstimates(scene_, box, hole);
    if (!targets.T_W_H && targets.T_W_O) targets.T_W_H = *targets.T_W_O * scene_.T_O_H();
    if (e.operator_has_yaw) planner_->generator().setTarget(e.q_meas[0], e.q_meas);
    if (!targets.empty() && planner_->update(e.t, e.q_meas, targets)) {
      const auto& r = planner_->lastResult();
      if (r && r->status != fov::FovStatus::kNoTarget) last_view_ = r->view_current;
    }
  }
  if (yaw_timeline_.empty() || e.t - yaw_timeline_.back()[0] >= 0.1) {
    const double target = planner_ && !e.operator_has_yaw ? planner_->target() : e.q_meas[0];
    yaw_timeline_.push_back({e.t, e.console.yaw_rad * kRadToDeg, target * kRadToDeg});
    while (!yaw_timeline_.empty() && e.t - yaw_timeline_.front()[0] > kTimelineS) {
      yaw_timeline_.pop_front();
    }
  }
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    PerceptionSnapshot& s = snapshot_;
    ++s.version;
    s.box = box;
    s.hole = hole;
    s.fov_planned = planner_ && planner_->plans() > 0;
    s.fov_target_rad = planner_ ? planner_->target() : 0.0;
    s.fov_target_changes = planner_ ? planner_->targetChanges() : 0;
    s.fov_score = last_view_ ? last_view_->score : 0.0;
    s.fov_visible = last_view_ ? last_view_->visible_count : 0;
    s.cam0_tags = static_cast<int>(rigs_[0].tags.size());
    s.cam0_hole = rigs_[0].hole.found;
    s.cam1_hole = rigs_[1].hole.found;
    s.cam1_hole_updates += cam1_hole_updates;
    for (int i = 0; i < 2; ++i) counts_.frames[i] += delta.frames[i];
    counts_.cam0_hole_accepted += delta.cam0_hole_accepted;
    counts_.cam0_without_hole += delta.cam0_without_hole;
    counts_.cam0_above_mouth += delta.cam0_above_mouth;
    counts_.cam0_without_hole_above_mouth += delta.cam0_without_hole_above_mouth;
    counts_.cam1_hole_accepted += delta.cam1_hole_accepted;
    counts_.false_holes += delta.false_holes;
    ++counts_.processed;
  }
  if (observer_) drawAndPublish(e, images);
}

void CameraWorker::drawAndPublish(const Exposure& e, const RenderResult* images[2]) {
  const TargetEstimate hole = tracker_.hole(e.t_ns);
  for (int i = 0; i < 2; ++i) {
    const RenderResult& image = *images[i];
    const mission::CameraRig& rig = rigs_[static_cast<std::size_t>(i)];
    if (image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) continue;
    cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    const int thick = std::max(1, image.width / 400);
    for (const TagDetection& d : rig.tags) {
      std::vector<Eigen::Vector2d> quad(d.corners.begin(), d.corners.end());
      polyline(bgr, quad, {0, 220, 0}, thick);
    }
    if (rig.hole.found)
      polyline(bgr, mission::ellipsePoints(rig.hole.ellipse), {0, 220, 255}, thick);
    Eigen::Isometry3d T_W_C;
    const bool have_pose = tracker_.cameraPoseAt(i, e.t_ns, &T_W_C);
    if (have_pose) T_W_C = e.tilt_belief * T_W_C;
    if (have_pose && hole.status == TargetStatus::kTracking) {
      polyline(bgr, mission::projectedRim(rig.belief, T_W_C, hole.T_W, scene_.hole_diameter_m),
               {255, 0, 255}, thick);
    }
    if (i == 0 && have_pose) {
      // The stick's right (red) and up (blue) as they move the tool in this image.
      const StickImageDirections d = stickImageDirections(rig.belief, T_W_C, e.p_W_E, e.R_W_F);
      Eigen::Vector2d uv;
      if (d.valid && project(rig.belief, T_W_C.inverse() * e.p_W_E, &uv)) {
        const double len = 0.12 * image.width;
        cv::arrowedLine(bgr, px(uv), px(uv + len * d.right_px_per_m.normalized()), {0, 0, 255},
                        2 * thick, cv::LINE_AA, 0, 0.2);
        cv::arrowedLine(bgr, px(uv), px(uv + len * d.up_px_per_m.normalized()), {255, 80, 0},
                        2 * thick, cv::LINE_AA, 0, 0.2);
      }
    }
    cv::Mat out = bgr;
    if (bgr.cols > kStreamWidth) {
      cv::resize(bgr, out, cv::Size(kStreamWidth, bgr.rows * kStreamWidth / bgr.cols), 0, 0,
                 cv::INTER_AREA);
    }
    char text[160];
    if (i == 0) {
      std::snprintf(text, sizeof(text), "cam0  t %.1f s  yaw %.1f deg  FoV %.2f (%d visible)", e.t,
                    e.console.yaw_rad * kRadToDeg, last_view_ ? last_view_->score : 0.0,
                    last_view_ ? last_view_->visible_count : 0);
    } else {
      std::snprintf(text, sizeof(text), "cam1  %s  %s", e.console.control,
                    rig.hole.found ? "hole seen" : "no hole");
    }
    cv::putText(out, text, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", out, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
    observer_->onFrame(i, std::move(jpeg));
  }
  observer_->onState(stateJson(e));
}

std::string CameraWorker::stateJson(const Exposure& e) const {
  const ConsoleStatus& c = e.console;
  // In the order the page lists them: the robot's numbers first, the FoV's ten terms last.
  nlohmann::ordered_json j;
  j["t"] = e.t;
  j["mission_state"] = c.mission_state;
  j["control"] = c.control;
  j["yaw_source"] = c.yaw_source;
  j["twist_frame"] = c.twist_frame;
  j["input"] = {{"status", c.input_status}, {"deadman", c.deadman}};
  j["robot"] = {{"yaw_deg", c.yaw_rad * kRadToDeg},
                {"yaw_target_deg", c.yaw_target_rad * kRadToDeg},
                {"ee_m", {c.ee_W.x(), c.ee_W.y(), c.ee_W.z()}},
                {"ee_speed_m_s", c.ee_speed_m_s},
                {"depth_mm", c.depth_m * 1e3},
                {"contact_N", c.contact_N},
                {"fixture_active", c.fixture_active}};
  const TargetEstimate box = tracker_.box(e.t_ns), hole = tracker_.hole(e.t_ns);
  j["perception"] = {{"box_tracked", box.status == TargetStatus::kTracking},
                     {"hole_tracked", hole.status == TargetStatus::kTracking},
                     {"cam0_tags", rigs_[0].tags.size()},
                     {"cam0_hole", rigs_[0].hole.found},
                     {"cam1_hole", rigs_[1].hole.found}};
  j["timing"] = {{"worst_control_period_ms", c.worst_period_ms}, {"late_periods", c.late_periods}};
  nlohmann::ordered_json fov = {{"enabled", planner_ != nullptr}};
  if (last_view_) {
    const fov::ViewTerms& t = last_view_->terms;
    fov["score"] = std::isfinite(last_view_->score) ? nlohmann::ordered_json(last_view_->score)
                                                    : nlohmann::ordered_json(nullptr);
    fov["visible"] = last_view_->visible_count;
    fov["hidden"] = last_view_->hidden_count;
    fov["terms"] = {{"hidden", t.hidden},
                    {"clearance", t.clearance},
                    {"in_frame", t.in_frame},
                    {"viewing_angle", t.viewing_angle},
                    {"image_size", t.image_size},
                    {"joystick_orthogonal", t.joystick_orthogonal},
                    {"joystick_aligned", t.joystick_aligned},
                    {"joystick_handedness", t.joystick_handedness},
                    {"joint_limits", t.joint_limits},
                    {"yaw_change", t.yaw_change}};
  }
  j["fov"] = fov;
  nlohmann::ordered_json timeline = nlohmann::ordered_json::array();
  for (const auto& p : yaw_timeline_) timeline.push_back({p[0], p[1], p[2]});
  j["yaw_timeline"] = timeline;
  return j.dump();
}

void CameraWorker::start() {
  stopping_ = false;
  thread_ = std::thread([this] { run(); });
}

void CameraWorker::submit(const Exposure& e) {
  {
    std::unique_lock<std::mutex> lock(slot_mutex_, std::try_to_lock);
    if (!lock.owns_lock()) {  // the worker is taking the previous one: skip this exposure
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (slot_) dropped_.fetch_add(1, std::memory_order_relaxed);
    slot_ = e;
  }
  slot_cv_.notify_one();
}

void CameraWorker::stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(slot_mutex_);
    stopping_ = true;
  }
  slot_cv_.notify_one();
  thread_.join();
}

void CameraWorker::run() {
  // Below the control loop: a late frame costs latency, a late control period costs stability.
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
  for (;;) {
    Exposure e;
    {
      std::unique_lock<std::mutex> lock(slot_mutex_);
      slot_cv_.wait(lock, [this] { return stopping_ || slot_.has_value(); });
      if (stopping_) break;
      e = *slot_;
      slot_.reset();
    }
    process(e);
  }
  renderer_.reset();  // the EGL context goes with the thread that made it
}

}  // namespace samfov::teleop
