#include "samfov/teleop/teleop_config.hpp"

#include "samfov/core/resources.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov::teleop {
namespace {

void readPositive(const yaml::Node& parent, const char* key, double& value) {
  if (!parent.has(key)) return;
  const yaml::Node node = parent[key];
  value = node.asDouble();
  if (!(value > 0.0) || value > 1e3) node.fail("expected a number in (0, 1000]");
}

}  // namespace

TeleopConfig loadTeleopConfig(const std::string& path) {
  const yaml::Node root = yaml::loadFile(path);
  TeleopConfig c;
  if (!root.node || root.node.IsNull()) return c;
  if (!root.isMap()) root.fail("expected a map");
  root.requireOnlyKeys({"twist_frame", "yaw", "input_timeout_s", "limits", "workspace", "fixture"});
  if (root.has("twist_frame")) {
    const std::string f = root["twist_frame"].asString();
    if (!fov::parseJoystickFrame(f, &c.twist_frame)) {
      root["twist_frame"].fail("expected 'world', 'base' or 'camera', got '" + f + "'");
    }
  }
  if (root.has("yaw")) {
    const std::string y = root["yaw"].asString();
    if (y != "fov" && y != "operator")
      root["yaw"].fail("expected 'fov' or 'operator', got '" + y + "'");
    c.fov_drives_yaw = y == "fov";
  }
  readPositive(root, "input_timeout_s", c.input_timeout_s);
  if (root.has("limits")) {
    const yaml::Node l = root["limits"];
    l.requireOnlyKeys({"linear_speed_m_s", "angular_speed_rad_s", "linear_accel_m_s2",
                       "angular_accel_rad_s2", "yaw_rate_rad_s", "yaw_accel_rad_s2", "max_lead_m"});
    TeleopLimits& x = c.limits;
    readPositive(l, "linear_speed_m_s", x.linear_speed_m_s);
    readPositive(l, "angular_speed_rad_s", x.angular_speed_rad_s);
    readPositive(l, "linear_accel_m_s2", x.linear_accel_m_s2);
    readPositive(l, "angular_accel_rad_s2", x.angular_accel_rad_s2);
    readPositive(l, "yaw_rate_rad_s", x.yaw_rate_rad_s);
    readPositive(l, "yaw_accel_rad_s2", x.yaw_accel_rad_s2);
    readPositive(l, "max_lead_m", x.max_lead_m);
  }
  if (root.has("workspace")) {
    const yaml::Node w = root["workspace"];
    w.requireOnlyKeys({"min_m", "max_m"});
    if (w.has("min_m")) c.limits.workspace_min = w["min_m"].asVector3();
    if (w.has("max_m")) c.limits.workspace_max = w["max_m"].asVector3();
    for (int i = 0; i < 3; ++i) {
      if (!(c.limits.workspace_min[i] < c.limits.workspace_max[i])) {
        w.fail("expected min_m < max_m on every axis");
      }
    }
  }
  if (root.has("fixture")) {
    const yaml::Node f = root["fixture"];
    f.requireOnlyKeys({"enabled", "capture_radius_m", "capture_height_m", "lateral_gain_1_s",
                       "angular_gain_1_s", "max_speed_m_s"});
    FixtureConfig& x = c.fixture;
    x.enabled = f.getBool("enabled", x.enabled);
    readPositive(f, "capture_radius_m", x.capture_radius_m);
    readPositive(f, "capture_height_m", x.capture_height_m);
    readPositive(f, "lateral_gain_1_s", x.lateral_gain_1_s);
    readPositive(f, "angular_gain_1_s", x.angular_gain_1_s);
    readPositive(f, "max_speed_m_s", x.max_speed_m_s);
  }
  return c;
}

std::string defaultTeleopConfigPath() { return dataPath("models/teleop/default.yaml"); }

}  // namespace samfov::teleop
