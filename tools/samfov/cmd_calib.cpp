// samfov calib intrinsics | hand-eye | eye-to-hand: camera calibration (issue 5).
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "option_checks.hpp"
#include "samfov/calibration/calibration_report.hpp"
#include "samfov/calibration/robot_poses.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"
#include "samfov/core/rotation.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"

namespace samfov::cli {
namespace {

struct IntrinsicsOptions {
  std::string images, target, model = "pinhole-radtan", out, report, name;
  bool fix_aspect = false, fix_k3 = false, refine = false, quiet = false;
  double huber_px = 1.0, max_view_rms_px = 0.0;
  int subpix_window = 11;
};

struct HandEyeCliOptions {
  std::string images, poses, target, camera, out, report, method = "park", urdf, dataset_camera;
  bool no_refine = false, single_start = false, quiet = false;
  double huber_px = 1.0, pixel_sigma_px = 0.5, robot_sigma_deg = 0.1, robot_sigma_m = 0.001;
};

ProgressFn progressPrinter(bool quiet) {
  if (quiet) return {};
  return [](const std::string& line) { std::cout << "calib: " << line << std::endl; };
}

int runIntrinsics(const IntrinsicsOptions& opt) {
  if (opt.model != "pinhole-radtan") {
    throw Error("--model", "unknown camera model '" + opt.model + "' (expected pinhole-radtan)");
  }
  const CalibrationTarget target = loadCalibrationTarget(opt.target);
  const std::vector<std::string> files = listImageFiles(opt.images);
  const ProgressFn progress = progressPrinter(opt.quiet);
  if (progress) progress(std::to_string(files.size()) + " images, " + target.describe());
  TargetDetectorOptions detector;
  detector.subpixel_half_window = opt.subpix_window;
  const std::vector<CalibrationView> views = detectViews(target, files, detector, progress);
  IntrinsicOptions options;
  options.fix_aspect = opt.fix_aspect;
  options.fix_k3 = opt.fix_k3;
  options.refine = opt.refine;
  options.huber_px = opt.huber_px;
  options.max_view_rms_px = opt.max_view_rms_px;
  IntrinsicResult result;
  try {
    result = calibrateIntrinsics(target, views, options, progress);
  } catch (const Error& e) {
    if (!opt.report.empty()) {
      std::vector<std::string> status;
      for (const auto& v : views) status.push_back(v.observation ? "target found" : "no target");
      writeFailureReport(opt.report, files, status, e.what());
      std::cerr << "calib: partial report in " << opt.report << "\n";
    }
    throw;
  }
  const std::string name =
      opt.name.empty() ? std::filesystem::path(opt.out).stem().string() : opt.name;
  saveIntrinsicCalibration(opt.out, result, name);
  if (!opt.report.empty()) writeIntrinsicReport(opt.report, result, target);
  for (const auto& w : result.warnings) std::cerr << "calib: warning: " << w << "\n";
  for (const auto& v : result.views) {
    if (v.status != "ok") std::cout << "calib: " << v.name << ": " << v.status << "\n";
  }
  const CameraModel& c = result.camera;
  std::cout << std::setprecision(6) << "fx " << c.fx << " fy " << c.fy << " cx " << c.cx << " cy "
            << c.cy << " k1 " << c.distortion[0] << " k2 " << c.distortion[1] << " p1 "
            << c.distortion[2] << " p2 " << c.distortion[3] << " k3 " << c.distortion[4] << "\n"
            << "rms " << result.rms_px << " px over " << result.used_views << " views -> "
            << opt.out << (opt.report.empty() ? "" : ", report in " + opt.report) << "\n";
  return 0;
}

int runHandEye(const HandEyeCliOptions& opt, HandEyeSetup setup) {
  const CalibrationTarget target = loadCalibrationTarget(opt.target);
  const CameraModel camera = loadCameraCalibration(opt.camera);
  HandEyeOptions options;
  options.setup = setup;
  options.method = parseHandEyeMethod(opt.method, "--method");
  options.refine = !opt.no_refine;
  options.multi_start = !opt.single_start;
  options.huber_px = opt.huber_px;
  options.pixel_sigma_px = opt.pixel_sigma_px;
  options.robot_rotation_sigma_deg = opt.robot_sigma_deg;
  options.robot_translation_sigma_m = opt.robot_sigma_m;
  const ProgressFn progress = progressPrinter(opt.quiet);

  std::vector<PosedImage> posed;
  if (isDirectory(opt.poses)) {
    const std::string cam = !opt.dataset_camera.empty()
                                ? opt.dataset_camera
                                : (setup == HandEyeSetup::kEyeInHand ? "cam1" : "cam0");
    posed = posesFromDataset(opt.poses, cam, setup,
                             loadUrdf(opt.urdf.empty() ? defaultUrdfPath() : opt.urdf));
    if (progress) progress(std::to_string(posed.size()) + " images of " + cam + " posed by FK");
  } else {
    if (opt.images.empty()) {
      throw Error("--images", "required unless --poses is a dataset folder");
    }
    posed = matchPosesToImages(readPosesCsv(opt.poses), listImageFiles(opt.images), opt.poses);
  }
  TargetDetector detector(target);
  std::vector<HandEyeView> views;
  for (std::size_t i = 0; i < posed.size(); ++i) {
    const GrayImage image = loadGrayImage(posed[i].image);
    if (camera.width > 0 && (image.width != camera.width || image.height != camera.height)) {
      throw Error(posed[i].image, "image is " + std::to_string(image.width) + "x" +
                                      std::to_string(image.height) + " but " + opt.camera +
                                      " is calibrated for " + std::to_string(camera.width) + "x" +
                                      std::to_string(camera.height));
    }
    HandEyeView v;
    v.name = posed[i].image;
    v.T_B_H = posed[i].T_B_H;
    v.observation = detector.detect(image.view());
    if (progress) {
      progress("[" + std::to_string(i + 1) + "/" + std::to_string(posed.size()) + "] " +
               std::filesystem::path(v.name).filename().string() + ": " +
               (v.observation ? std::to_string(v.observation->uv.size()) + " points"
                              : std::string("target not found, skipped")));
    }
    views.push_back(v);
  }
  HandEyeResult result;
  try {
    result = calibrateHandEye(target, camera, views, options, progress);
  } catch (const Error& e) {
    if (!opt.report.empty()) {
      std::vector<std::string> names, status;
      for (const auto& v : views) {
        names.push_back(v.name);
        status.push_back(v.observation ? "target found" : "no target");
      }
      writeFailureReport(opt.report, names, status, e.what());
      std::cerr << "calib: partial report in " << opt.report << "\n";
    }
    throw;
  }
  saveHandEyeCalibration(opt.out, camera, result);
  if (!opt.report.empty()) writeHandEyeReport(opt.report, result, camera);
  for (const auto& w : result.warnings) std::cerr << "calib: warning: " << w << "\n";
  const bool in_hand = setup == HandEyeSetup::kEyeInHand;
  const Eigen::Vector3d t = result.X.translation();
  const Eigen::Vector3d tu = thetaUFromRotation(result.X.linear()) * 180.0 / M_PI;
  const double deg = 180.0 / M_PI;
  std::cout << std::setprecision(6) << (in_hand ? "T_F_C" : "T_B_C") << ": t [" << t.x() << " "
            << t.y() << " " << t.z() << "] m, theta-u [" << tu.x() << " " << tu.y() << " " << tu.z()
            << "] deg\n"
            << "3-sigma: rotation [" << 3 * result.X_sigma[0] * deg << " "
            << 3 * result.X_sigma[1] * deg << " " << 3 * result.X_sigma[2] * deg
            << "] deg, translation [" << 3e3 * result.X_sigma[3] << " " << 3e3 * result.X_sigma[4]
            << " " << 3e3 * result.X_sigma[5] << "] mm\n"
            << "consistency: rotation RMS " << result.consistency.rotation_rms_deg
            << " deg, translation RMS " << 1e3 * result.consistency.translation_rms_m << " mm\n"
            << "rms " << result.rms_px << " px over " << result.used_views << " views -> "
            << opt.out << (opt.report.empty() ? "" : ", report in " + opt.report) << "\n";
  return 0;
}

void addHandEyeOptions(CLI::App* sub, HandEyeCliOptions& o) {
  sub->add_option("--images", o.images, "folder or glob of images (not with a dataset --poses)");
  sub->add_option("--poses", o.poses,
                  "CSV image,tx,ty,tz,qx,qy,qz,qw (m; the body carrying the camera or the "
                  "target, in the robot base) or a dataset folder with joints/data.csv")
      ->required();
  sub->add_option("--target", o.target, "target YAML (calib/targets/)")->required();
  sub->add_option("--camera", o.camera, "intrinsics YAML (samfov calib intrinsics)")->required();
  sub->add_option("--out", o.out, "output calibration YAML")->required();
  sub->add_option("--method", o.method, "closed form: park|tsai|horaud|andreff|daniilidis");
  sub->add_option("--report", o.report, "report folder");
  sub->add_option("--urdf", o.urdf, "URDF for a dataset --poses (default models/sam.urdf)");
  sub->add_option("--dataset-camera", o.dataset_camera,
                  "camera folder of a dataset (default cam1 for hand-eye, cam0 for eye-to-hand)");
  sub->add_flag("--no-refine", o.no_refine, "keep the closed form (no Ceres refinement)");
  sub->add_flag("--single-start", o.single_start,
                "refine only from --method's closed form (default: from every method)");
  sub->add_option("--huber-px", o.huber_px, "robust loss scale (px, default 1)")
      ->check(positiveUpTo(100.0));
  sub->add_option("--pixel-sigma", o.pixel_sigma_px, "image point noise (px, default 0.5)")
      ->check(positiveUpTo(100.0));
  sub->add_option("--robot-sigma-deg", o.robot_sigma_deg,
                  "robot pose rotation noise (deg, default 0.1; 0: poses exact)")
      ->check(numberIn(0.0, 90.0));
  sub->add_option("--robot-sigma-m", o.robot_sigma_m,
                  "robot pose translation noise (m, default 0.001; 0: poses exact)")
      ->check(numberIn(0.0, 10.0));
  sub->add_flag("--quiet", o.quiet, "no progress lines");
}

const Registrar registrar("calib", [](CLI::App& app) -> std::function<int()> {
  auto intr = std::make_shared<IntrinsicsOptions>();
  auto he = std::make_shared<HandEyeCliOptions>();
  auto eth = std::make_shared<HandEyeCliOptions>();
  CLI::App* calib =
      app.add_subcommand("calib", "Camera calibration: intrinsics, hand-eye, eye-to-hand");
  calib->require_subcommand(1);
  CLI::App* si =
      calib->add_subcommand("intrinsics", "Pinhole + radtan intrinsics from target views");
  si->add_option("--images", intr->images, "folder or glob of images")->required();
  si->add_option("--target", intr->target, "target YAML (calib/targets/)")->required();
  si->add_option("--model", intr->model, "camera model (pinhole-radtan)");
  si->add_flag("--fix-aspect", intr->fix_aspect, "fx = fy");
  si->add_flag("--fix-k3", intr->fix_k3, "k3 = 0");
  si->add_flag("--refine", intr->refine, "Ceres refinement with a Huber loss after OpenCV");
  si->add_option("--huber-px", intr->huber_px, "robust loss scale (px, default 1)")
      ->check(positiveUpTo(100.0));
  si->add_option("--max-view-rms", intr->max_view_rms_px,
                 "drop views whose RMS exceeds this (px) and solve again (0: keep all)")
      ->check(numberIn(0.0, 1000.0));
  si->add_option("--subpix-window", intr->subpix_window,
                 "cornerSubPix half window (px, default 11 as OpenCV's sample; 0: adaptive)")
      ->check(numberIn(0, 100));
  si->add_option("--out", intr->out, "output calibration YAML")->required();
  si->add_option("--report", intr->report, "report folder");
  si->add_option("--name", intr->name, "camera_name in the YAML (default: --out's stem)");
  si->add_flag("--quiet", intr->quiet, "no progress lines");
  CLI::App* sh = calib->add_subcommand("hand-eye", "Camera on the flange: solve T_F_C");
  addHandEyeOptions(sh, *he);
  CLI::App* se = calib->add_subcommand(
      "eye-to-hand", "Camera on the platform, target on the end effector: solve T_B_C and T_E_T");
  addHandEyeOptions(se, *eth);
  return [=]() -> int {
    if (si->parsed()) return runIntrinsics(*intr);
    if (sh->parsed()) return runHandEye(*he, HandEyeSetup::kEyeInHand);
    if (se->parsed()) return runHandEye(*eth, HandEyeSetup::kEyeToHand);
    return 1;
  };
});

}  // namespace
}  // namespace samfov::cli
