// samfov fov: the base yaw that gives cam0 the best view of the targets (samfov::fov), with the
// arm configuration the controller would reach there; optionally the objective over the whole
// yaw range (--sweep) and cam0's rendered view before and after (--render).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "option_checks.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"
#include "samfov/core/resources.hpp"
#include "samfov/fov/fov_optimizer.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/perception/default_camera_path.hpp"
#include "samfov/perception/hole_detector.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov::cli {
namespace {

using nlohmann::ordered_json;
constexpr double kRadToDeg = 180.0 / M_PI;

struct FovCliOptions {
  std::string scenario;
  std::string q_text;
  bool degrees = false;
  bool allow_outside_limits = false;
  std::string scene;
  std::string targets;
  std::string urdf;
  std::string calib;
  std::string config;
  std::string joystick_frame;
  double sweep_deg = 0.0;
  std::string render_dir;
  bool json = false;
};

Eigen::Matrix4d matrixFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 4) throw Error(where, "expected a 4x4 matrix (4 rows)");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    if (!j[r].is_array() || j[r].size() != 4) throw Error(where, "expected 4 numbers per row");
    for (int c = 0; c < 4; ++c) {
      if (!j[r][c].is_number()) throw Error(where, "expected numbers");
      m(r, c) = j[r][c].get<double>();
    }
  }
  if (!m.allFinite()) throw Error(where, "expected finite numbers");
  return m;
}

Eigen::Vector3d vectorFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) throw Error(where, "expected 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw Error(where, "expected numbers");
    v[i] = j[i].get<double>();
  }
  if (!v.allFinite()) throw Error(where, "expected finite numbers");
  return v;
}

/// The box and the hole in W from one `samfov detect --json --scene ... --q ...` line (the
/// scene gives the box geometry and tag layout).
fov::ViewTargets targetsFromDetectJson(const std::string& path, const Scene& layout) {
  requireReadableFile(path, "targets file");
  std::ifstream in(path);
  if (!in) throw Error(path, "cannot open the targets file");
  std::string line, text;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    text = line;
    break;  // the first JSON line
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(
        path, std::string("expected one JSON object per line (samfov detect --json): ") + e.what());
  }
  if (!j.is_object()) throw Error(path, "expected a JSON object (samfov detect --json)");
  fov::ViewTargets t;
  t.box_size_m = layout.box_size_m;
  t.tags = layout.tags;
  t.hole_diameter_m = layout.hole_diameter_m;
  if (j.contains("box") && j["box"].is_object() && j["box"].contains("T_W_O")) {
    Eigen::Isometry3d T;
    T.matrix() = matrixFromJson(j["box"]["T_W_O"], path + ": box.T_W_O");
    t.T_W_O = T;
  }
  if (j.contains("hole") && j["hole"].is_object() && j["hole"].value("found", false) &&
      j["hole"].contains("center_W") && j["hole"].contains("axis_W")) {
    const Eigen::Vector3d c = vectorFromJson(j["hole"]["center_W"], path + ": hole.center_W");
    Eigen::Vector3d z = vectorFromJson(j["hole"]["axis_W"], path + ": hole.axis_W");
    if (!(z.norm() > 1e-9)) throw Error(path, "hole.axis_W: expected a non-zero vector");
    z.normalize();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), z).toRotationMatrix();
    T.translation() = c;
    t.T_W_H = T;
  }
  if (t.empty()) {
    throw Error(path,
                "no targets: expected box.T_W_O or a found hole with center_W (run samfov "
                "detect with --scene, --camera and --q)");
  }
  return t;
}

ordered_json termsJson(const fov::ViewTerms& t) {
  ordered_json j;
  j["hidden"] = t.hidden;
  j["clearance"] = t.clearance;
  j["in_frame"] = t.in_frame;
  j["viewing_angle"] = t.viewing_angle;
  j["image_size"] = t.image_size;
  j["joystick_orthogonal"] = t.joystick_orthogonal;
  j["joystick_aligned"] = t.joystick_aligned;
  j["joystick_handedness"] = t.joystick_handedness;
  j["joint_limits"] = t.joint_limits;
  j["yaw_change"] = t.yaw_change;
  return j;
}

ordered_json joystickJson(const fov::JoystickView& v) {
  ordered_json j;
  j["valid"] = v.valid;
  j["x_px_per_m"] = {v.x_px_per_m.x(), v.x_px_per_m.y()};
  j["y_px_per_m"] = {v.y_px_per_m.x(), v.y_px_per_m.y()};
  j["angle_deg"] = v.angle_deg;
  j["mirrored"] = v.mirrored;
  return j;
}

ordered_json featuresJson(const std::vector<fov::ViewFeature>& features,
                          const fov::ViewEvaluation& view) {
  ordered_json list = ordered_json::array();
  for (size_t i = 0; i < features.size(); ++i) {
    const fov::FeatureView& v = view.features[i];
    ordered_json f;
    f["name"] = features[i].name;
    f["visible"] = v.visible;
    f["in_frame"] = v.in_frame;
    f["occluded_by"] =
        v.occluded_by.empty() ? nlohmann::json(nullptr) : nlohmann::json(v.occluded_by);
    f["clearance_m"] = v.clearance_m;
    f["pixel"] = v.in_front ? nlohmann::json({v.pixel.x(), v.pixel.y()}) : nlohmann::json(nullptr);
    list.push_back(f);
  }
  return list;
}

/// cam0's render at q with what samfov's perception detects drawn on it, and the predicted
/// features (green: visible, red: hidden).
cv::Mat annotatedView(const RobotModel& model, const Scene& scene, const CameraModel& cam,
                      const VectorN& q, const std::vector<fov::ViewFeature>& features,
                      const fov::ViewEvaluation& view, const std::string& title, int* tags_found,
                      bool* hole_found) {
  RobotData data;
  const Eigen::Isometry3d T_W_C = cameraPoseInWorld(model, data, q, cam);
  const SceneRenderer renderer(model, scene);
  const RenderResult r = renderer.render(cam, T_W_C, q, RenderOptions{});
  cv::Mat rgb(r.height, r.width, CV_8UC3, const_cast<std::uint8_t*>(r.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  AprilTagDetector detector(AprilTagParams{});
  const GrayImageView gray{r.gray.data(), r.width, r.height, r.width};
  const std::vector<TagDetection> tags = detector.detect(gray);
  const BoxPose box = estimateBoxPose(cam, scene, tags);
  const HoleDetection hole = detectHole(cam, scene, gray, &box);
  *tags_found = static_cast<int>(tags.size());
  *hole_found = hole.found;
  for (const TagDetection& d : tags) {
    for (int k = 0; k < 4; ++k) {
      const auto& a = d.corners[k];
      const auto& b = d.corners[(k + 1) % 4];
      cv::line(bgr, {int(a.x()), int(a.y())}, {int(b.x()), int(b.y())}, {0, 220, 0}, 3);
    }
    cv::putText(bgr, std::to_string(d.id), {int(d.center.x()) - 8, int(d.center.y()) + 8},
                cv::FONT_HERSHEY_SIMPLEX, 0.9, {0, 220, 0}, 2);
  }
  if (hole.found) {
    const ImageEllipse& e = hole.ellipse;
    cv::ellipse(
        bgr,
        cv::RotatedRect({float(e.center.x()), float(e.center.y())},
                        {float(e.major_px), float(e.minor_px)}, float(e.angle_rad * kRadToDeg)),
        {255, 200, 0}, 3);
  }
  for (size_t i = 0; i < features.size(); ++i) {
    const fov::FeatureView& v = view.features[i];
    if (!v.in_front) continue;
    cv::circle(bgr, {int(v.pixel.x()), int(v.pixel.y())}, 5,
               v.visible ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255), cv::FILLED);
  }
  const std::string caption = title + "  tags detected: " + std::to_string(tags.size()) +
                              "  hole: " + (hole.found ? "found" : "not found");
  cv::rectangle(bgr, {0, 0}, {bgr.cols, 44}, {0, 0, 0}, cv::FILLED);
  cv::putText(bgr, caption, {12, 31}, cv::FONT_HERSHEY_SIMPLEX, 0.9, {255, 255, 255}, 2);
  return bgr;
}

int runFov(const FovCliOptions& opt) {
  if (!opt.scenario.empty() && !opt.q_text.empty()) {
    throw Error("samfov fov", "give either a SCENARIO or --q, not both");
  }
  if (opt.scenario.empty() && opt.q_text.empty()) {
    throw Error("samfov fov", "expected a SCENARIO.yaml or --q \"a0 ... a7\"");
  }
  const VectorN q = opt.scenario.empty() ? parseJointVector(opt.q_text, "--q", opt.degrees)
                                         : scenarioInitialQ(opt.scenario);
  const RobotModel model = loadUrdf(opt.urdf.empty() ? defaultUrdfPath() : opt.urdf);
  checkJointLimits(model, q, opt.q_text.empty() ? opt.scenario + ": initial_q_deg" : "--q",
                   opt.q_text.empty() || opt.degrees, opt.allow_outside_limits);
  const Scene scene = loadScene(opt.scene.empty() ? defaultScenePath() : opt.scene);
  const std::string calib = opt.calib.empty() ? defaultCameraPath("cam0") : opt.calib;
  const CameraModel cam = loadCameraCalibration(calib);
  requireExtrinsics(cam, calib, "samfov fov (cam0)");
  fov::FovConfig config =
      fov::loadFovConfig(opt.config.empty() ? fov::defaultFovConfigPath() : opt.config);
  if (!opt.joystick_frame.empty()) {
    if (!fov::parseJoystickFrame(opt.joystick_frame, &config.joystick_frame)) {
      throw Error("--joystick-frame",
                  "expected 'world', 'base' or 'camera', got '" + opt.joystick_frame + "'");
    }
  }
  if (!std::isfinite(opt.sweep_deg) || opt.sweep_deg < 0.0 ||
      (opt.sweep_deg > 0 && opt.sweep_deg < 0.01)) {
    throw Error("--sweep", "expected a step in degrees >= 0.01");
  }
  const fov::ViewTargets targets = opt.targets.empty() ? fov::targetsFromScene(scene)
                                                       : targetsFromDetectJson(opt.targets, scene);

  fov::FovOptimizer optimizer(model, cam, config);
  const fov::FovResult r = optimizer.solve(q, targets);
  const auto& features = optimizer.objective().features();

  ordered_json out;
  out["status"] = fov::toString(r.status);
  out["psi_current_deg"] = q[0] * kRadToDeg;
  out["psi_star_deg"] = r.psi_star * kRadToDeg;
  out["q_star"] = std::vector<double>(r.q_star.data(), r.q_star.data() + kDof);
  out["score"] = r.view_star.score;
  out["terms"] = termsJson(r.view_star.terms);
  out["score_current"] = r.view_current.score;
  out["terms_current"] = termsJson(r.view_current.terms);
  out["visible"] = r.view_star.visible_count;
  out["visible_current"] = r.view_current.visible_count;
  out["feature_count"] = features.size();
  out["features"] = featuresJson(features, r.view_star);
  out["features_current"] = featuresJson(features, r.view_current);
  out["joystick"] = {{"frame", fov::toString(config.joystick_frame)},
                     {"current", joystickJson(r.view_current.joystick)},
                     {"star", joystickJson(r.view_star.joystick)}};
  out["feasible_range_deg"] = {r.feasible_lower * kRadToDeg, r.feasible_upper * kRadToDeg};
  out["evaluations"] = r.evaluations;
  out["solve_ms"] = r.solve_ms;
  if (opt.sweep_deg > 0.0) {
    ordered_json sweep = ordered_json::array();
    for (const fov::SweepSample& s : optimizer.sweep(q, targets, opt.sweep_deg * M_PI / 180.0)) {
      ordered_json e;
      e["psi_deg"] = s.psi * kRadToDeg;
      e["feasible"] = s.feasible;
      e["score"] = s.feasible ? nlohmann::json(s.score) : nlohmann::json(nullptr);
      if (s.feasible) e["terms"] = termsJson(s.terms);
      sweep.push_back(e);
    }
    out["sweep"] = sweep;
  }

  if (!opt.render_dir.empty()) {
    std::filesystem::create_directories(opt.render_dir);
    int tags_before = 0, tags_after = 0;
    bool hole_before = false, hole_after = false;
    char title[128];
    std::snprintf(title, sizeof(title), "current yaw %.1f deg, score %.2f", q[0] * kRadToDeg,
                  r.view_current.score);
    const cv::Mat before = annotatedView(model, scene, cam, q, features, r.view_current, title,
                                         &tags_before, &hole_before);
    std::snprintf(title, sizeof(title), "psi* %.1f deg, score %.2f", r.psi_star * kRadToDeg,
                  r.view_star.score);
    const cv::Mat after = annotatedView(model, scene, cam, r.q_star, features, r.view_star, title,
                                        &tags_after, &hole_after);
    cv::Mat both;
    cv::hconcat(before, after, both);
    const std::string base = opt.render_dir + "/";
    if (!cv::imwrite(base + "current.png", before) || !cv::imwrite(base + "psi_star.png", after) ||
        !cv::imwrite(base + "before_after.png", both)) {
      throw Error(opt.render_dir, "cannot write the rendered views");
    }
    out["render"] = {{"dir", opt.render_dir},
                     {"tags_detected_current", tags_before},
                     {"hole_found_current", hole_before},
                     {"tags_detected_star", tags_after},
                     {"hole_found_star", hole_after}};
    if (out.contains("sweep")) {
      std::ofstream(base + "fov.json") << out.dump() << "\n";
      const std::string script = dataPath("tools/plot_fov_sweep.py");
      const std::string cmd = "/usr/bin/python3 '" + script + "' '" + base + "fov.json' '" + base +
                              "sweep.png' > /dev/null 2>&1";
      if (std::system(cmd.c_str()) != 0) {
        std::cerr << "samfov fov: plotting the sweep failed (" << script
                  << "); fov.json is written\n";
      }
    }
  }

  if (opt.json) {
    std::cout << out.dump() << "\n";
  } else {
    std::printf(
        "status %s: yaw %.2f -> %.2f deg, score %.3f -> %.3f, visible features %d -> %d of %zu\n",
        fov::toString(r.status), q[0] * kRadToDeg, r.psi_star * kRadToDeg, r.view_current.score,
        r.view_star.score, r.view_current.visible_count, r.view_star.visible_count,
        features.size());
    std::printf("joystick (%s): image angle %.1f -> %.1f deg%s; %d evaluations in %.2f ms\n",
                fov::toString(config.joystick_frame), r.view_current.joystick.angle_deg,
                r.view_star.joystick.angle_deg, r.view_star.joystick.mirrored ? " (mirrored)" : "",
                r.evaluations, r.solve_ms);
    std::printf("q_star [deg]:");
    for (int i = 0; i < kDof; ++i) std::printf(" %.3f", r.q_star[i] * kRadToDeg);
    std::printf("\n");
  }
  return 0;
}

const Registrar registrar("fov", [](CLI::App& app) -> std::function<int()> {
  auto opt = std::make_shared<FovCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "fov",
      "Choose the base yaw that gives cam0 the best view of the box, its tags and the hole, "
      "with the tool tip held (occlusion by the arm, in-frame margins, viewing angle, image size, "
      "joystick-to-image mapping, joint limits)");
  sub->add_option("scenario", opt->scenario, "scenario YAML; its initial_q_deg is used")
      ->check(CLI::ExistingFile);
  sub->add_option("--q", opt->q_text, "current joint angles, 8 values (rad, or deg with --deg)");
  sub->add_flag("--deg", opt->degrees, "read --q in degrees");
  sub->add_flag("--allow-outside-limits", opt->allow_outside_limits, kAllowOutsideLimitsHelp);
  sub->add_option("--scene", opt->scene,
                  "scene: targets and box geometry (default models/scene.yaml)");
  sub->add_option("--targets", opt->targets,
                  "targets from a `samfov detect --json --scene --camera --q` line (box.T_W_O, "
                  "hole.center_W/axis_W) instead of the scene's poses");
  sub->add_option("--urdf", opt->urdf, "URDF (default: models/sam.urdf)");
  sub->add_option("--calib", opt->calib, "cam0 calibration with T_B_C (default: calib/cam0.yaml)");
  sub->add_option("--config", opt->config, "FoV config (default: models/fov/default.yaml)");
  sub->add_option("--joystick-frame", opt->joystick_frame, "world | base | camera (overrides the config)");
  sub->add_option("--sweep", opt->sweep_deg,
                  "add the objective every STEP_DEG over the yaw range (>= 0.01; 0: no sweep)")
      ->check(numberIn(0.0, 360.0));
  sub->add_option("--render", opt->render_dir,
                  "write cam0's rendered views at the current yaw and at psi* (detections drawn) "
                  "to DIR, and sweep.png with --sweep");
  sub->add_flag("--json", opt->json, "print one JSON object");
  return [opt] { return runFov(*opt); };
});

}  // namespace
}  // namespace samfov::cli
