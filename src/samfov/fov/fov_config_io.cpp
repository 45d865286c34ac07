#include "samfov/core/error.hpp"
#include "samfov/core/yaml_util.hpp"
#include "samfov/fov/fov_config.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace samfov::fov {
namespace {

void readNonNegative(const yaml::Node& parent, const char* key, double& value) {
  if (!parent.has(key)) return;
  const yaml::Node node = parent[key];
  value = node.asDouble();
  if (value < 0.0) node.fail("expected a number >= 0");
}

void readPositive(const yaml::Node& parent, const char* key, double& value) {
  if (!parent.has(key)) return;
  const yaml::Node node = parent[key];
  value = node.asDouble();
  if (!(value > 0.0)) node.fail("expected a number > 0");
}

void readInt(const yaml::Node& parent, const char* key, int lo, int hi, int& value) {
  if (!parent.has(key)) return;
  const yaml::Node node = parent[key];
  value = node.asInt();
  if (value < lo || value > hi) {
    node.fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

}  // namespace

const char* toString(JoystickFrame frame) {
  switch (frame) {
    case JoystickFrame::kWorld: return "world";
    case JoystickFrame::kBase: return "base";
    case JoystickFrame::kCamera: return "camera";
  }
  return "?";
}

bool parseJoystickFrame(const std::string& name, JoystickFrame* frame) {
  for (JoystickFrame f : {JoystickFrame::kWorld, JoystickFrame::kBase, JoystickFrame::kCamera}) {
    if (name == toString(f)) {
      *frame = f;
      return true;
    }
  }
  return false;
}

FovConfig loadFovConfig(const std::string& path) {
  const yaml::Node root = yaml::loadFile(path);
  FovConfig c;
  if (!root.node || root.node.IsNull()) return c;  // an empty file: all defaults
  if (!root.isMap()) root.fail("expected a map");
  root.requireOnlyKeys({"weights", "features", "margins", "joystick", "solver", "predictor"});
  if (root.has("weights")) {
    const yaml::Node w = root["weights"];
    w.requireOnlyKeys({"hidden", "clearance", "in_frame", "viewing_angle", "image_size",
                       "joystick_orthogonal", "joystick_aligned", "joystick_handedness",
                       "joint_limits", "yaw_change"});
    FovWeights& x = c.weights;
    readNonNegative(w, "hidden", x.hidden);
    readNonNegative(w, "clearance", x.clearance);
    readNonNegative(w, "in_frame", x.in_frame);
    readNonNegative(w, "viewing_angle", x.viewing_angle);
    readNonNegative(w, "image_size", x.image_size);
    readNonNegative(w, "joystick_orthogonal", x.joystick_orthogonal);
    readNonNegative(w, "joystick_aligned", x.joystick_aligned);
    readNonNegative(w, "joystick_handedness", x.joystick_handedness);
    readNonNegative(w, "joint_limits", x.joint_limits);
    readNonNegative(w, "yaw_change", x.yaw_change);
  }
  if (root.has("features")) {
    const yaml::Node f = root["features"];
    f.requireOnlyKeys({"hole_rim_points"});
    readInt(f, "hole_rim_points", 3, 256, c.hole_rim_points);
  }
  if (root.has("margins")) {
    const yaml::Node m = root["margins"];
    m.requireOnlyKeys({"visible_clearance_m", "visible_margin_px", "clearance_safe_m",
                       "in_frame_px", "box_size_ref_px", "hole_size_ref_px", "joint_safe_deg",
                       "joint_limit_deg", "hinge_smoothing"});
    readNonNegative(m, "visible_clearance_m", c.visible_clearance_m);
    readNonNegative(m, "visible_margin_px", c.visible_margin_px);
    readPositive(m, "clearance_safe_m", c.clearance_safe_m);
    readPositive(m, "in_frame_px", c.in_frame_margin_px);
    readPositive(m, "box_size_ref_px", c.box_size_ref_px);
    readPositive(m, "hole_size_ref_px", c.hole_size_ref_px);
    if (m.has("joint_safe_deg")) {
      readPositive(m, "joint_safe_deg", c.joint_margin_safe_rad);
      c.joint_margin_safe_rad *= kDegToRad;
    }
    if (m.has("joint_limit_deg")) {
      readNonNegative(m, "joint_limit_deg", c.joint_limit_margin_rad);
      c.joint_limit_margin_rad *= kDegToRad;
    }
    readPositive(m, "hinge_smoothing", c.hinge_smoothing);
  }
  if (root.has("joystick")) {
    const yaml::Node j = root["joystick"];
    j.requireOnlyKeys({"frame"});
    if (j.has("frame")) {
      const std::string frame = j["frame"].asString();
      if (!parseJoystickFrame(frame, &c.joystick_frame)) {
        j["frame"].fail("expected 'world', 'base' or 'camera', got '" + frame + "'");
      }
    }
  }
  if (root.has("solver")) {
    const yaml::Node s = root["solver"];
    s.requireOnlyKeys({"grid_samples", "refine_candidates", "refine_max_iterations",
                       "fine_step_deg", "yaw_min_deg", "yaw_max_deg", "hysteresis"});
    readInt(s, "grid_samples", 4, 3600, c.grid_samples);
    readInt(s, "refine_candidates", 0, 64, c.refine_candidates);
    readInt(s, "refine_max_iterations", 1, 1000, c.refine_max_iterations);
    if (s.has("fine_step_deg")) {
      const yaml::Node n = s["fine_step_deg"];
      const double deg = n.asDouble();
      if (!(deg >= 0.01 && deg <= 10.0)) n.fail("expected a step in [0.01, 10] deg");
      c.fine_step_rad = deg * kDegToRad;
    }
    if (s.has("yaw_min_deg")) c.yaw_min_rad = s["yaw_min_deg"].asDouble() * kDegToRad;
    if (s.has("yaw_max_deg")) c.yaw_max_rad = s["yaw_max_deg"].asDouble() * kDegToRad;
    if (!(c.yaw_min_rad < c.yaw_max_rad)) s.fail("expected yaw_min_deg < yaw_max_deg");
    readNonNegative(s, "hysteresis", c.hysteresis);
  }
  if (root.has("predictor")) {
    const yaml::Node p = root["predictor"];
    p.requireOnlyKeys({"step_deg"});
    if (p.has("step_deg")) {
      const yaml::Node n = p["step_deg"];
      const double deg = n.asDouble();
      if (!(deg > 0.0 && deg <= 30.0)) n.fail("expected a step in (0, 30] deg");
      c.predictor_step_rad = deg * kDegToRad;
    }
  }
  return c;
}

std::string defaultFovConfigPath() { return modelsDir() + "/fov/default.yaml"; }

}  // namespace samfov::fov
