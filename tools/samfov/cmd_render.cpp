// samfov render: render what cam0 or cam1 sees at a joint configuration (PNG), with optional
// ground-truth label and depth images; prints one JSON object (poses, visible pixels per label).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <iostream>
#include <map>
#include <memory>

#include "cli_util.hpp"
#include "command.hpp"
#include "option_checks.hpp"
#include "samfov/core/error.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/perception/default_camera_path.hpp"
#include "samfov/render/image_files.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov::cli {
namespace {

struct RenderCliOptions {
  std::string scenario;
  std::string q_text;
  bool degrees = false;
  bool allow_outside_limits = false;
  std::string camera;
  std::string calib;
  std::string urdf;
  std::string scene;
  std::string out;
  std::string labels;
  std::string labels_colour;
  std::string depth;
  bool gray = false;
  RenderOptions render;
  bool no_distort = false;
  bool no_robot = false;
};

nlohmann::json matrixJson(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  const Eigen::Matrix4d m = T.matrix();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

std::string labelName(std::uint16_t label) {
  if (isTagLabel(label)) return "tag" + std::to_string(tagIdOfLabel(label));
  switch (label) {
    case kLabelNone:
      return "none";
    case kLabelFloor:
      return "floor";
    case kLabelBox:
      return "box";
    case kLabelHole:
      return "hole";
    case kLabelHoleRim:
      return "hole_rim";
    case kLabelArm:
      return "arm";
    case kLabelPeg:
      return "peg";
    case kLabelPlanarTarget:
      return "target";
    default:
      return "label" + std::to_string(label);
  }
}

int runRender(const RenderCliOptions& opt) {
  if (!opt.scenario.empty() && !opt.q_text.empty()) {
    throw Error("samfov render", "give either a SCENARIO or --q, not both");
  }
  if (opt.camera != "cam0" && opt.camera != "cam1") {
    throw Error("--camera", "expected cam0 or cam1, got '" + opt.camera + "'");
  }
  VectorN q = VectorN::Zero();
  if (!opt.scenario.empty()) q = scenarioInitialQ(opt.scenario);
  if (!opt.q_text.empty()) q = parseJointVector(opt.q_text, "--q", opt.degrees);

  const RobotModel model = loadUrdf(opt.urdf.empty() ? defaultUrdfPath() : opt.urdf);
  checkJointLimits(model, q, opt.q_text.empty() ? opt.scenario + ": initial_q_deg" : "--q",
                   opt.q_text.empty() || opt.degrees, opt.allow_outside_limits);
  const Scene scene = loadScene(opt.scene.empty() ? defaultScenePath() : opt.scene);
  const std::string calib = opt.calib.empty() ? defaultCameraPath(opt.camera) : opt.calib;
  const CameraModel cam = loadCameraCalibration(calib);
  requireExtrinsics(cam, calib, "samfov render --camera " + opt.camera,
                    opt.camera == "cam0" ? "platform" : "lwr_flange");

  RobotData data;
  const Eigen::Isometry3d T_W_C = cameraPoseInWorld(model, data, q, cam);

  RenderOptions options = opt.render;
  options.distort = !opt.no_distort;
  options.draw_robot = !opt.no_robot;
  const SceneRenderer renderer(model, scene);
  const RenderResult r = renderer.render(cam, T_W_C, q, options);

  if (opt.gray) {
    writePng8(opt.out, r.width, r.height, 1, r.gray);
  } else {
    writePng8(opt.out, r.width, r.height, 3, r.rgb);
  }
  if (!opt.labels.empty()) writePng16(opt.labels, r.width, r.height, r.labels);
  if (!opt.labels_colour.empty()) {
    writePng8(opt.labels_colour, r.width, r.height, 3, labelColours(r));
  }
  if (!opt.depth.empty()) writePng16(opt.depth, r.width, r.height, depthMillimetres(r));

  std::map<std::uint16_t, long> counts;
  for (std::uint16_t label : r.labels) ++counts[label];
  nlohmann::json out;
  out["image"] = opt.out;
  out["camera"] = opt.camera;
  out["width"] = r.width;
  out["height"] = r.height;
  nlohmann::json q_deg = nlohmann::json::array();
  for (int i = 0; i < kDof; ++i) q_deg.push_back(q[i] * 180.0 / M_PI);
  out["q_deg"] = q_deg;
  out["T_W_C"] = matrixJson(T_W_C);
  out["T_C_O"] = matrixJson(r.T_C_O);
  out["T_C_H"] = matrixJson(r.T_C_H);
  nlohmann::json tags = nlohmann::json::object();
  for (const auto& [id, T] : r.T_C_tag) tags[std::to_string(id)] = matrixJson(T);
  out["T_C_tag"] = tags;
  nlohmann::json pixels = nlohmann::json::object();
  for (const auto& [label, n] : counts) pixels[labelName(label)] = n;
  out["label_pixels"] = pixels;
  std::cout << out.dump() << "\n";
  return 0;
}

const Registrar registrar("render", [](CLI::App& app) -> std::function<int()> {
  auto opt = std::make_shared<RenderCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "render",
      "Render cam0's or cam1's view of the scene (OpenGL ES offscreen) to PNG, with optional "
      "ground-truth labels (16-bit PNG of label values: 0 none, 1 floor, 2 box, 3 hole, "
      "4 hole rim, 5 arm, 6 peg, 1000+id tag) and depth (16-bit PNG, millimetres, 0 = none)");
  sub->add_option("scenario", opt->scenario, "scenario YAML; its initial_q_deg is used")
      ->check(CLI::ExistingFile);
  sub->add_option("--q", opt->q_text, "joint angles, 8 values (rad, or deg with --deg)");
  sub->add_flag("--deg", opt->degrees, "read --q in degrees");
  sub->add_flag("--allow-outside-limits", opt->allow_outside_limits, kAllowOutsideLimitsHelp);
  sub->add_option("--camera", opt->camera, "cam0 (platform) or cam1 (flange)")->required();
  sub->add_option("--calib", opt->calib, "camera calibration (default: calib/<camera>.yaml)");
  sub->add_option("--urdf", opt->urdf, "URDF (default: models/sam.urdf)");
  sub->add_option("--scene", opt->scene, "scene (default: models/scene.yaml)");
  sub->add_option("--out", opt->out, "output PNG (RGB; grey with --gray)")->required();
  sub->add_flag("--gray", opt->gray, "write the grey image instead of RGB");
  sub->add_option("--labels", opt->labels, "label image, 16-bit PNG of label values");
  sub->add_option("--labels-colour", opt->labels_colour, "label image in colour, for people");
  sub->add_option("--depth", opt->depth, "depth image, 16-bit PNG in millimetres");
  sub->add_option("--noise", opt->render.noise_std, "Gaussian noise std, grey levels")
      ->check(numberIn(0.0, 100.0));
  sub->add_option("--seed", opt->render.seed, "noise seed")->check(numberIn(0, 1e15));
  sub->add_option("--exposure", opt->render.exposure, "exposure gain")->check(numberIn(0.0, 100.0));
  sub->add_option("--blur", opt->render.motion_blur_px, "motion blur length, px")
      ->check(numberIn(0.0, 200.0));
  sub->add_option("--blur-angle", opt->render.motion_blur_angle_rad, "motion blur direction, rad")
      ->check(numberIn(-2.0 * M_PI, 2.0 * M_PI));
  sub->add_option("--supersample", opt->render.supersample, "supersampling factor k")
      ->check(numberIn(1, 8));
  sub->add_flag("--no-distort", opt->no_distort, "render the pinhole image (no lens distortion)");
  sub->add_flag("--no-robot", opt->no_robot, "do not draw the arm");
  return [opt] { return runRender(*opt); };
});

}  // namespace
}  // namespace samfov::cli
