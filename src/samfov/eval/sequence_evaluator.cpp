#include "samfov/eval/sequence_evaluator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <future>

#include "samfov/core/error.hpp"
#include "samfov/core/rotation.hpp"
#include "samfov/dataset/frame_image.hpp"
#include "samfov/fov/fov_optimizer.hpp"
#include "samfov/fov/view_objective.hpp"
#include "samfov/fov/view_targets.hpp"
#include "samfov/model/platform_tilt.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/perception/hole_detector.hpp"
#include "samfov/perception/tag_corner_refinement.hpp"
#include "samfov/perception/target_tracker.hpp"
#include "samfov/perception/tracked_detector.hpp"

namespace samfov::eval {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// The ground truth at t: linear in position, slerp in rotation between the samples around t;
/// the end sample within 50 ms outside the recorded span; none farther.
bool truthAt(const std::vector<dataset::GroundTruthSample>& gt, std::int64_t t,
             Eigen::Isometry3d* T_W_O, Eigen::Isometry3d* T_W_H) {
  constexpr std::int64_t kSlackNs = 50'000'000;
  if (gt.empty()) return false;
  if (t <= gt.front().timestamp_ns) {
    if (gt.front().timestamp_ns - t > kSlackNs) return false;
    *T_W_O = gt.front().T_W_O;
    *T_W_H = gt.front().T_W_H;
    return true;
  }
  if (t >= gt.back().timestamp_ns) {
    if (t - gt.back().timestamp_ns > kSlackNs) return false;
    *T_W_O = gt.back().T_W_O;
    *T_W_H = gt.back().T_W_H;
    return true;
  }
  const auto hi = std::lower_bound(
      gt.begin(), gt.end(), t,
      [](const dataset::GroundTruthSample& s, std::int64_t v) { return s.timestamp_ns < v; });
  const auto lo = hi - 1;
  const double s = static_cast<double>(t - lo->timestamp_ns) /
                   static_cast<double>(hi->timestamp_ns - lo->timestamp_ns);
  const auto blend = [s](const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.translation() = (1.0 - s) * a.translation() + s * b.translation();
    const Eigen::Quaterniond qa(a.linear());
    const Eigen::Quaterniond qb = alignedQuaternion(Eigen::Quaterniond(b.linear()), qa);
    out.linear() = qa.slerp(s, qb).toRotationMatrix();
    return out;
  };
  *T_W_O = blend(lo->T_W_O, hi->T_W_O);
  *T_W_H = blend(lo->T_W_H, hi->T_W_H);
  return true;
}

/// Whether a reader's issue lost a camera frame (a data.csv row or an image of a camera).
bool losesFrame(const dataset::DatasetIssue& issue, const dataset::Dataset& data) {
  if (!issue.skipped) return false;
  for (const dataset::CameraStream& cam : data.cameras) {
    const std::string csv = cam.dir + "/data.csv";
    if (issue.file == csv && issue.line > 1) return true;
    if (issue.file.rfind(cam.dir + "/data/", 0) == 0) return true;
  }
  return false;
}

struct Camera {
  std::string name;
  CameraModel model;
  const dataset::CameraStream* stream = nullptr;
  std::unique_ptr<TrackedTagDetector> detector;
  std::unique_ptr<fov::ViewObjective> view;
  bool view_has_targets = false;
  Eigen::Isometry3d view_T_W_O = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d view_T_W_H = Eigen::Isometry3d::Identity();
  std::string view_from;
};

struct Item {
  std::int64_t t = 0;
  int camera = 0;
  const dataset::Frame* frame = nullptr;
};

}  // namespace

struct SequenceEvaluator::Impl {
  const RobotModel& model;
  Scene scene;
  fov::FovConfig fov_config;
  std::vector<CameraModel> fallbacks;
  EvalOptions options;

  /// The camera model for a stream: its sensor.yaml, completed (mount frame) or replaced by
  /// the fallback of the same name. Throws samfov::Error when neither says where it is.
  CameraModel cameraFor(const dataset::CameraStream& stream) const {
    const CameraModel* fallback = nullptr;
    for (const CameraModel& c : fallbacks)
      if (c.name == stream.name) fallback = &c;
    if (stream.sensor) {
      CameraModel cam = stream.sensor->camera;
      if (cam.mount_frame.empty() && fallback) cam.mount_frame = fallback->mount_frame;
      if (cam.mount_frame.empty())
        throw Error(stream.dir + "/sensor.yaml",
                    "no mount frame (samfov's mount_frame key) and no calibration file for '" +
                        stream.name + "': expected 'platform' or 'lwr_flange'");
      return cam;
    }
    if (!fallback)
      throw Error(stream.dir + "/sensor.yaml",
                  "missing, and no calibration file for camera '" + stream.name + "'");
    return *fallback;
  }
};

SequenceEvaluator::SequenceEvaluator(const RobotModel& model, const Scene& scene,
                                     const fov::FovConfig& fov_config,
                                     std::vector<CameraModel> cameras, const EvalOptions& options)
    : impl_(new Impl{model, scene, fov_config, std::move(cameras), options}) {}

SequenceEvaluator::~SequenceEvaluator() = default;

SequenceResult SequenceEvaluator::evaluate(const dataset::Dataset& data,
                                           const std::function<void(int)>& progress) {
  const Clock::time_point wall0 = Clock::now();
  const Impl& im = *impl_;
  const EvalOptions& opt = im.options;
  SequenceResult result;
  result.dir = data.dir;
  result.name = std::filesystem::path(data.dir).lexically_normal().filename().string();
  if (result.name.empty() || result.name == ".")
    result.name =
        std::filesystem::path(data.dir).lexically_normal().parent_path().filename().string();
  result.has_groundtruth = data.has_groundtruth;
  for (const dataset::DatasetIssue& issue : data.issues) {
    const bool lost = losesFrame(issue, data);
    result.skipped.push_back(
        {issue.file, issue.line, dataset::toString(issue.reason), issue.detail, lost});
    if (lost) {
      ++result.frames_total;
      ++result.frames_skipped;
    }
  }

  // Cameras, their detectors and occlusion views; a camera eval cannot place is skipped whole.
  std::vector<Camera> cams;
  for (const dataset::CameraStream& stream : data.cameras) {
    Camera cam;
    cam.name = stream.name;
    cam.stream = &stream;
    try {
      cam.model = im.cameraFor(stream);
      cameraMountFrame(im.model, cam.model);  // throws on an unknown mount
    } catch (const Error& e) {
      result.skipped.push_back({stream.dir, 0, "unusable_camera", e.what(), true});
      result.frames_total += static_cast<int>(stream.frames.size());
      result.frames_skipped += static_cast<int>(stream.frames.size());
      continue;
    }
    AprilTagParams params;
    params.family = im.scene.family;
    params.decimate = opt.detector_decimate;
    params.refine_corners = true;
    cam.detector = std::make_unique<TrackedTagDetector>(params);
    cam.detector->detector().setLensUndistortion(lensUndistortionOf(cam.model));
    cam.view = std::make_unique<fov::ViewObjective>(im.model, cam.model, im.fov_config);
    cams.push_back(std::move(cam));
  }
  std::vector<CameraModel> models;
  for (const Camera& c : cams) models.push_back(c.model);
  TargetTracker tracker(im.model, models, im.scene);
  RobotData robot_data;

  // The FoV optimizer is cam0's (the platform camera whose view it optimises).
  int fov_camera = -1;
  for (std::size_t i = 0; i < cams.size(); ++i)
    if (cams[i].name == "cam0" && cams[i].model.mount_frame == "platform")
      fov_camera = static_cast<int>(i);
  std::unique_ptr<fov::FovOptimizer> optimizer;
  if (fov_camera >= 0 && opt.fov_every > 0)
    optimizer = std::make_unique<fov::FovOptimizer>(
        im.model, cams[static_cast<std::size_t>(fov_camera)].model, im.fov_config);
  int cam0_frames = 0;

  // Every camera's frames in timestamp order (cam0 first at a tie).
  std::vector<Item> order;
  for (std::size_t i = 0; i < cams.size(); ++i)
    for (const dataset::Frame& f : cams[i].stream->frames)
      order.push_back({f.timestamp_ns, static_cast<int>(i), &f});
  std::stable_sort(order.begin(), order.end(), [](const Item& a, const Item& b) {
    return a.t != b.t ? a.t < b.t : a.camera < b.camera;
  });
  result.frames_total += static_cast<int>(order.size());

  // Images decoded ahead on other threads.
  std::deque<std::future<std::pair<dataset::FrameImage, double>>> decoded;
  std::size_t next_decode = 0;
  const auto launch = [&] {
    while (next_decode < order.size() &&
           decoded.size() < static_cast<std::size_t>(std::max(1, opt.decode_ahead))) {
      const dataset::Frame* frame = order[next_decode++].frame;
      decoded.push_back(
          std::async(opt.decode_ahead > 0 ? std::launch::async : std::launch::deferred, [frame] {
            const Clock::time_point t0 = Clock::now();
            dataset::FrameImage image = dataset::loadFrameImage(*frame);
            return std::make_pair(std::move(image), msSince(t0));
          }));
    }
  };

  std::size_t next_joint = 0;
  int done = 0;
  for (const Item& item : order) {
    launch();
    auto [image, decode_ms] = decoded.front().get();
    decoded.pop_front();
    Camera& cam = cams[static_cast<std::size_t>(item.camera)];
    const auto skip = [&](const std::string& reason, const std::string& detail) {
      result.skipped.push_back({item.frame->path, item.frame->line, reason, detail, true});
      ++result.frames_skipped;
      if (progress) progress(++done);
    };
    if (!image.ok) {
      skip(dataset::toString(image.reason), image.detail);
      continue;
    }
    dataset::JointSample js;
    const dataset::JointLookup lookup =
        dataset::interpolateJoints(data.joints, item.t, &js, opt.max_joint_gap_ns);
    if (lookup != dataset::JointLookup::kOk || !js.q.allFinite()) {
      skip("no_joint_state", std::string("no joint state at the image's timestamp (") +
                                 dataset::toString(lookup) + ")");
      continue;
    }
    // The tracker interpolates joint states itself: give it the samples up to just past t.
    while (next_joint < data.joints.size() &&
           data.joints[next_joint].timestamp_ns <= item.t + opt.max_joint_gap_ns) {
      tracker.addJointState(data.joints[next_joint].timestamp_ns, data.joints[next_joint].q);
      ++next_joint;
    }

    FrameRow row;
    row.timestamp_ns = item.t;
    row.camera = cam.name;
    row.ms.decode = decode_ms;
    const GrayImageView view{image.image.pixels.data(), image.image.width, image.image.height,
                             image.image.width};

    // The platform's tilt from the IMU columns, about the suspension point.
    const bool tilted = opt.use_imu && std::isfinite(js.imu_roll) && std::isfinite(js.imu_pitch);
    const Eigen::Isometry3d T_tilt =
        tilted ? platformTiltTransform(js.imu_roll, js.imu_pitch, opt.p_W_S)
               : Eigen::Isometry3d::Identity();
    const Eigen::Isometry3d T_W_C_arm = cameraPoseInWorld(im.model, robot_data, js.q, cam.model);
    const Eigen::Isometry3d T_W_C = T_tilt * T_W_C_arm;

    Clock::time_point t0 = Clock::now();
    const std::vector<TagDetection> tags = cam.detector->detect(view);
    row.ms.detect = msSince(t0);
    for (const TagDetection& d : tags) {
      row.tags.push_back({d.id, d.decision_margin, d.corners});
      row.tag_ids.push_back(d.id);
    }
    row.n_tags = static_cast<int>(tags.size());

    t0 = Clock::now();
    const BoxPose box = estimateBoxPose(cam.model, im.scene, tags);
    row.ms.box = msSince(t0);
    t0 = Clock::now();
    const Eigen::Vector3d up_C = T_W_C.linear().transpose() * Eigen::Vector3d::UnitZ();
    const HoleDetection hole = detectHole(cam.model, im.scene, view, &box, &up_C);
    row.ms.hole = msSince(t0);
    row.hole_status = toString(hole.status);

    // The tracker, with the measurement turned by the tilt (its kinematics is the arm's).
    t0 = Clock::now();
    CameraFrame cf;
    cf.camera_index = item.camera;
    cf.exposure_ns = item.t;
    cf.box = box;
    cf.hole = hole;
    if (tilted) {
      const Eigen::Isometry3d X = T_W_C_arm.inverse() * T_tilt * T_W_C_arm;
      cf.box.T_C_O = X * cf.box.T_C_O;
      cf.hole.center_C = X * cf.hole.center_C;
      cf.hole.axis_C = X.linear() * cf.hole.axis_C;
    }
    tracker.addFrame(cf);
    const TargetEstimate box_est = tracker.box(item.t), hole_est = tracker.hole(item.t);
    row.ms.track = msSince(t0);
    if (box.ok()) {
      row.box_measured = true;
      row.T_W_O_measured = T_W_C * box.T_C_O;
    }
    if (hole.found) {
      row.hole_measured = true;
      row.p_W_H_measured = T_W_C * hole.center_C;
    }
    if (box_est.status == TargetStatus::kTracking) {
      row.box_tracked = true;
      row.T_W_O = box_est.T_W;
    }
    if (hole_est.status == TargetStatus::kTracking) {
      row.hole_tracked = true;
      row.p_W_H = hole_est.T_W.translation();
    }

    // Errors against the truth.
    Eigen::Isometry3d T_W_O_true, T_W_H_true;
    const bool truth = truthAt(data.groundtruth, item.t, &T_W_O_true, &T_W_H_true);
    if (truth) {
      if (row.box_tracked) {
        row.box_error_m = (row.T_W_O.translation() - T_W_O_true.translation()).norm();
        row.box_error_deg =
            rotationAngle(row.T_W_O.linear().transpose() * T_W_O_true.linear()) * 180.0 / M_PI;
      }
      if (row.box_measured)
        row.box_measured_error_m =
            (row.T_W_O_measured.translation() - T_W_O_true.translation()).norm();
      if (row.hole_tracked) row.hole_error_m = (row.p_W_H - T_W_H_true.translation()).norm();
      if (row.hole_measured)
        row.hole_measured_error_m = (row.p_W_H_measured - T_W_H_true.translation()).norm();
    }

    // Visibility at the recorded joint state, of the truth (else the estimates, else the
    // scene file's poses). The robot and its cameras are tilted rigidly: the targets are
    // brought into the untilted frame the oracle poses the robot in.
    t0 = Clock::now();
    fov::ViewTargets targets;
    if (truth) {
      row.targets_from = "groundtruth";
      targets = fov::targetsFromScene(im.scene);
      targets.T_W_O = T_W_O_true;
      targets.T_W_H = T_W_H_true;
    } else if (row.box_tracked || row.hole_tracked) {
      row.targets_from = "estimate";
      targets = fov::targetsFromEstimates(im.scene, box_est, hole_est);
    } else {
      row.targets_from = "scene";
      targets = fov::targetsFromScene(im.scene);
    }
    if (tilted) {
      if (targets.T_W_O) targets.T_W_O = T_tilt.inverse() * *targets.T_W_O;
      if (targets.T_W_H) targets.T_W_H = T_tilt.inverse() * *targets.T_W_H;
    }
    const Eigen::Isometry3d T_W_O_view = targets.T_W_O.value_or(Eigen::Isometry3d::Identity());
    const Eigen::Isometry3d T_W_H_view = targets.T_W_H.value_or(Eigen::Isometry3d::Identity());
    if (!cam.view_has_targets || cam.view_from != row.targets_from ||
        !T_W_O_view.isApprox(cam.view_T_W_O, 1e-12) ||
        !T_W_H_view.isApprox(cam.view_T_W_H, 1e-12)) {
      cam.view->setTargets(targets);
      cam.view_has_targets = true;
      cam.view_from = row.targets_from;
      cam.view_T_W_O = T_W_O_view;
      cam.view_T_W_H = T_W_H_view;
    }
    fov::ViewEvaluation ev;
    cam.view->evaluate(js.q, js.q[0], &ev, true);
    const std::vector<fov::ViewFeature>& features = cam.view->features();
    for (std::size_t i = 0; i < features.size() && i < ev.features.size(); ++i) {
      const fov::FeatureView& fv = ev.features[i];
      FeatureRow fr;
      fr.name = features[i].name;
      fr.in_frame = fv.in_frame;
      fr.occluded = fv.in_frame && fv.occluded;
      fr.occluded_by = fr.occluded ? fv.occluded_by : std::string();
      if (fv.in_front) fr.pixel = fv.pixel;
      row.features_in_frame += fr.in_frame;
      row.features_occluded += fr.occluded;
      if (fr.name == "hole.centre") row.hole_occluded = fr.occluded;
      if (fr.occluded && std::find(row.occluders.begin(), row.occluders.end(), fr.occluded_by) ==
                             row.occluders.end())
        row.occluders.push_back(fr.occluded_by);
      row.features.push_back(std::move(fr));
    }
    row.ms.occlusion = msSince(t0);

    // cam0: the recorded yaw's FoV score, and the optimizer's best from this state.
    if (optimizer && item.camera == fov_camera && !targets.empty() &&
        cam0_frames++ % opt.fov_every == 0) {
      t0 = Clock::now();
      const fov::FovResult r = optimizer->solve(js.q, targets, js.q[0]);
      row.ms.fov = msSince(t0);
      row.yaw_deg = js.q[0] * 180.0 / M_PI;
      if (r.status != fov::FovStatus::kNoTarget && r.status != fov::FovStatus::kInfeasible) {
        row.fov_score = r.view_current.score;
        row.fov_best_yaw_deg = r.psi_star * 180.0 / M_PI;
        row.fov_best_score = std::max(r.view_star.score, r.view_current.score);
        row.better_yaw = r.status == fov::FovStatus::kOk;
      }
    } else if (item.camera == fov_camera) {
      row.yaw_deg = js.q[0] * 180.0 / M_PI;
    }
    result.rows.push_back(std::move(row));
    if (progress) progress(++done);
  }
  result.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return result;
}

}  // namespace samfov::eval
