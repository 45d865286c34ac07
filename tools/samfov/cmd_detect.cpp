// samfov detect: AprilTag detection (and, with a camera, tag poses; with a scene, the box pose and
// the hole) on image files, one JSON object per image (JSON lines).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <iostream>
#include <memory>
#include <new>
#include <optional>

#include "cli_util.hpp"
#include "command.hpp"
#include "option_checks.hpp"
#include "samfov/core/error.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/perception/hole_detector.hpp"
#include "samfov/perception/image_io.hpp"
#include "samfov/perception/tag_corner_refinement.hpp"
#include "samfov/perception/tag_pose.hpp"

namespace samfov::cli {
namespace {

struct DetectOptions {
  std::vector<std::string> images;
  AprilTagParams params;
  std::string refine_edges = "on";
  std::string refine_corners = "off";
  std::string camera;
  double tag_size = 0.0;
  std::string scene;
  std::string q_text;
  std::string urdf;
  bool degrees = false;
  bool allow_outside_limits = false;
  bool json = false;
};

nlohmann::ordered_json matrixJson(const Eigen::Matrix4d& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

nlohmann::ordered_json vectorJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::ordered_json ellipseJson(const ImageEllipse& e) {
  return {{"center", {e.center.x(), e.center.y()}},
          {"major_px", e.major_px},
          {"minor_px", e.minor_px},
          {"angle_deg", e.angle_rad * 180.0 / M_PI}};
}

nlohmann::ordered_json processImage(const std::string& path, AprilTagDetector& detector,
                                    const std::optional<CameraModel>& camera, double tag_size,
                                    const std::optional<Scene>& scene,
                                    const std::optional<Eigen::Isometry3d>& T_W_C) {
  const GrayImage image = loadGrayImage(path);
  if (camera && (image.width != camera->width || image.height != camera->height)) {
    throw Error(path, "image is " + std::to_string(image.width) + "x" +
                          std::to_string(image.height) + " but the camera '" + camera->name +
                          "' is " + std::to_string(camera->width) + "x" +
                          std::to_string(camera->height));
  }
  const auto detections = detector.detect(image.view());
  nlohmann::ordered_json out;
  out["image"] = path;
  out["width"] = image.width;
  out["height"] = image.height;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const TagDetection& d : detections) {
    nlohmann::ordered_json j;
    j["id"] = d.id;
    j["hamming"] = d.hamming;
    j["decision_margin"] = d.decision_margin;
    nlohmann::ordered_json corners = nlohmann::ordered_json::array();
    for (const auto& p : d.corners) corners.push_back({p.x(), p.y()});
    j["corners"] = corners;
    j["center"] = {d.center.x(), d.center.y()};
    double size = tag_size;
    if (scene) {
      if (const TagMarker* tag = scene->findTag(d.id)) size = tag->size_m;
    }
    if (camera && size > 0.0) {
      const TagPose pose = estimateTagPoseIppe(*camera, d.corners, size);
      if (pose.valid) {
        j["T_C_tag"] = matrixJson(pose.T_C_tag.matrix());
        j["tag_size_m"] = size;
        j["reprojection_rms_px"] = pose.reprojection_rms_px;
        j["alternative_rms_px"] = pose.alternative_rms_px;
      }
    }
    list.push_back(j);
  }
  out["detections"] = list;
  if (scene && camera) {
    const BoxPose box = estimateBoxPose(*camera, *scene, detections);
    nlohmann::ordered_json b;
    b["status"] = toString(box.status);
    if (box.status != BoxPoseStatus::kNoTags) {
      b["T_C_O"] = matrixJson(box.T_C_O.matrix());
      b["rms"] = box.rms_px;
      b["num_points"] = box.num_points;
      Eigen::Vector3d sigma;
      for (int i = 0; i < 3; ++i) sigma[i] = std::sqrt(std::max(0.0, box.covariance(3 + i, 3 + i)));
      b["translation_sigma_m"] = vectorJson(sigma);
    }
    if (T_W_C && box.status != BoxPoseStatus::kNoTags)
      b["T_W_O"] = matrixJson((*T_W_C * box.T_C_O).matrix());
    b["used_tags"] = box.used_tags;
    b["rejected_tags"] = box.rejected_tags;
    b["occluded_tags"] = box.occluded_tags;
    out["box"] = b;
    // With the camera's pose the hole axis is expected along the world's up (the top face is
    // horizontal): that resolves the direct method's two-fold axis and checks its tilt.
    std::optional<Eigen::Vector3d> up_C;
    if (T_W_C) up_C = T_W_C->linear().transpose() * Eigen::Vector3d::UnitZ();
    const HoleDetection hole =
        detectHole(*camera, *scene, image.view(), &box, up_C ? &*up_C : nullptr);
    nlohmann::ordered_json h;
    h["found"] = hole.found;
    h["status"] = toString(hole.status);
    h["method"] = toString(hole.method);
    if (!hole.reason.empty()) h["reason"] = hole.reason;
    if (hole.rim_seen_fraction >= 0.0) {
      h["predicted"] = ellipseJson(hole.predicted);
      h["rim_seen_fraction"] = hole.rim_seen_fraction;
      h["center_tolerance_px"] = hole.center_tolerance_px;
    }
    if (hole.status == HoleStatus::kRejectedInconsistent) {
      h["rejected_ellipse"] = ellipseJson(hole.ellipse);
      h["rejected_range_m"] = hole.range_m;
      h["rejected_edge_rms_px"] = hole.edge_rms_px;
    }
    if (hole.found) {
      h["center"] = vectorJson(hole.center_C);
      h["axis"] = vectorJson(hole.axis_C);
      h["axis_ambiguous"] = hole.axis_ambiguous;
      h["ellipse"] = ellipseJson(hole.ellipse);
      h["edge_rms_px"] = hole.edge_rms_px;
      if (T_W_C) {
        const HoleInWorld w = holeInWorld(hole, *T_W_C);
        h["center_W"] = vectorJson(w.center_W);
        h["axis_W"] = vectorJson(w.axis_W);
      }
    }
    out["hole"] = h;
  }
  return out;
}

void printText(const nlohmann::ordered_json& j) {
  std::cout << j["image"].get<std::string>() << ": " << j["width"] << "x" << j["height"] << ", "
            << j["detections"].size() << " detection(s)\n";
  for (const auto& d : j["detections"]) {
    std::cout << "  id " << d["id"] << " hamming " << d["hamming"] << " margin "
              << d["decision_margin"].get<double>() << " corners " << d["corners"].dump() << "\n";
    if (d.contains("T_C_tag")) std::cout << "    T_C_tag " << d["T_C_tag"].dump() << "\n";
  }
  if (j.contains("box")) std::cout << "  box " << j["box"].dump() << "\n";
  if (j.contains("hole")) std::cout << "  hole " << j["hole"].dump() << "\n";
}

int runDetect(DetectOptions opt) {
  if (opt.refine_edges != "on" && opt.refine_edges != "off") {
    throw Error("--refine-edges", "expected 'on' or 'off', got '" + opt.refine_edges + "'");
  }
  opt.params.refine_edges = opt.refine_edges == "on";
  if (opt.refine_corners != "on" && opt.refine_corners != "off") {
    throw Error("--refine-corners", "expected 'on' or 'off', got '" + opt.refine_corners + "'");
  }
  opt.params.refine_corners = opt.refine_corners == "on";
  if (!std::isfinite(opt.tag_size) || opt.tag_size < 0.0) {
    throw Error("--tag-size", "expected a size in metres >= 0 (0: no pose)");
  }
  std::optional<CameraModel> camera;
  if (!opt.camera.empty()) camera = loadCameraCalibration(opt.camera);
  if (opt.tag_size > 0.0 && !camera) throw Error("--tag-size", "needs --camera CALIB.yaml");
  std::optional<Scene> scene;
  if (!opt.scene.empty()) {
    if (!camera) throw Error("--scene", "needs --camera CALIB.yaml");
    scene = loadScene(opt.scene);
    if (opt.params.family != scene->family) {
      throw Error("--scene", "scene family '" + scene->family + "' differs from --family '" +
                                 opt.params.family + "'");
    }
  }
  if (!opt.urdf.empty() && opt.q_text.empty()) {
    throw Error("--urdf", "only used with --q (the camera's pose in the world)");
  }
  std::optional<Eigen::Isometry3d> T_W_C;
  if (!opt.q_text.empty()) {
    if (!camera) throw Error("--q", "needs --camera CALIB.yaml (its mount frame and extrinsics)");
    requireExtrinsics(*camera, opt.camera, "samfov detect --q");
    const RobotModel model = loadUrdf(opt.urdf.empty() ? defaultUrdfPath() : opt.urdf);
    const VectorN q = parseJointVector(opt.q_text, "--q", opt.degrees);
    checkJointLimits(model, q, "--q", opt.degrees, opt.allow_outside_limits);
    RobotData data;
    try {
      T_W_C = cameraPoseInWorld(model, data, q, *camera);
    } catch (const Error& e) {
      throw Error(opt.camera, e.what());
    }
  }
  AprilTagDetector detector(opt.params);
  // With a camera, the corner refinement fits the tag edges in undistorted pixels, where they
  // are straight.
  if (camera && opt.params.refine_corners)
    detector.setLensUndistortion(lensUndistortionOf(*camera));
  int failures = 0;
  // One error line per bad image, whatever noticed it (the reader, OpenCV, the detector); the
  // rest of the batch goes on and the exit code is 1.
  for (const std::string& path : opt.images) {
    nlohmann::ordered_json line;
    std::string error;
    try {
      line = processImage(path, detector, camera, opt.tag_size, scene, T_W_C);
    } catch (const Error& e) {
      error = e.what();
    } catch (const cv::Exception& e) {
      error = path + ": OpenCV: " + e.err;
    } catch (const std::bad_alloc&) {
      error = path + ": out of memory";
    }
    if (!error.empty()) {
      ++failures;
      for (char& c : error) {
        if (c == '\n' || c == '\r') c = ' ';
      }
      if (opt.json) {
        std::cout << nlohmann::ordered_json{{"image", path}, {"error", error}}.dump() << std::endl;
      } else {
        std::cerr << "samfov detect: error: " << error << "\n";
      }
      continue;
    }
    if (opt.json) {
      std::cout << line.dump() << std::endl;
    } else {
      printText(line);
    }
  }
  return failures == 0 ? 0 : 1;
}

const Registrar registrar("detect", [](CLI::App& app) -> std::function<int()> {
  auto opt = std::make_shared<DetectOptions>();
  CLI::App* sub = app.add_subcommand(
      "detect", "AprilTag detection (tag poses, box pose and hole with a camera and scene)");
  sub->add_option("images", opt->images, "image files (PNG, JPEG, ...)")->required();
  sub->add_option("--family", opt->params.family, "tag family (default tag36h11)");
  sub->add_option("--decimate", opt->params.decimate, "quad_decimate (default 2)")
      ->check(numberIn(1.0, 16.0));
  sub->add_option("--sigma", opt->params.sigma, "quad_sigma, Gaussian blur (default 0)")
      ->check(numberIn(0.0, 20.0));
  sub->add_option("--threads", opt->params.threads, "detector threads (default 1)")
      ->check(numberIn(1, 64));
  sub->add_option("--refine-edges", opt->refine_edges, "on|off (default on)");
  sub->add_option("--refine-corners", opt->refine_corners,
                  "on|off: sub-pixel edge-line corner refinement (default off: "
                  "libapriltag's raw corners)");
  sub->add_option("--camera", opt->camera, "OpenCV FileStorage calibration (calib/cam0.yaml)");
  sub->add_option("--tag-size", opt->tag_size,
                  "tag size in metres (black square edge), for T_C_tag")
      ->check(positiveUpTo(10.0));
  sub->add_option("--scene", opt->scene, "scene file (models/scene.yaml): box pose and hole");
  sub->add_option("--q", opt->q_text,
                  "joint angles (8 values) at the exposure: adds world-frame box and hole");
  sub->add_flag("--deg", opt->degrees, "read --q in degrees");
  sub->add_flag("--allow-outside-limits", opt->allow_outside_limits, kAllowOutsideLimitsHelp);
  sub->add_option("--urdf", opt->urdf, "robot URDF for --q (default: models/sam.urdf)");
  sub->add_flag("--json", opt->json, "one JSON object per image (JSON lines)");
  return [opt] { return runDetect(*opt); };
});

}  // namespace
}  // namespace samfov::cli
