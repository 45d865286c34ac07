#include "samfov/model/robot_description.hpp"

#include <filesystem>
#include <system_error>

#include "samfov/core/error.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;

std::string linkName(const yaml::Node& frames, const char* key, const std::string& fallback) {
  if (!frames.has(key)) return fallback;
  const std::string name = frames[key].asString();
  if (name.empty()) frames[key].fail("expected a URDF link name");
  return name;
}

}  // namespace

RobotDescription loadRobotDescription(const std::string& path) {
  const yaml::Node root = yaml::loadFile(path);
  if (!root.isMap()) root.fail("expected a map with urdf, frames and joints");
  root.requireOnlyKeys({"urdf", "frames", "joints"});
  RobotDescription d;
  d.source_file = path;
  const std::string urdf = root["urdf"].asString();
  if (urdf.empty()) root["urdf"].fail("expected the URDF's path");
  const fs::path urdf_path(urdf);
  d.urdf = urdf_path.is_absolute() ? urdf : (fs::path(path).parent_path() / urdf_path).string();
  if (root.has("frames")) {
    const yaml::Node frames = root["frames"];
    if (!frames.isMap()) frames.fail("expected a map of role: link name");
    frames.requireOnlyKeys({"tool_tip", "flange", "platform", "arm_base", "cam0", "cam1"});
    d.tool_tip = linkName(frames, "tool_tip", d.tool_tip);
    d.flange = linkName(frames, "flange", d.flange);
    d.platform = linkName(frames, "platform", d.platform);
    d.arm_base = linkName(frames, "arm_base", d.arm_base);
    d.cam0 = linkName(frames, "cam0", d.cam0);
    d.cam1 = linkName(frames, "cam1", d.cam1);
  }
  if (root.has("joints")) {
    const yaml::Node joints = root["joints"];
    if (!joints.isSequence() || joints.size() != 8) {
      joints.fail("expected the 8 revolute joints' names, base yaw first");
    }
    for (std::size_t i = 0; i < joints.size(); ++i) d.joints.push_back(joints.at(i).asString());
  }
  return d;
}

RobotDescription robotDescriptionFor(const std::string& urdf_path) {
  const fs::path urdf(urdf_path);
  const fs::path beside = urdf.parent_path() / (urdf.stem().string() + ".robot.yaml");
  std::error_code ec;
  if (!fs::is_regular_file(beside, ec)) {
    RobotDescription d;
    d.urdf = urdf_path;
    return d;
  }
  RobotDescription d = loadRobotDescription(beside.string());
  if (!fs::equivalent(d.urdf, urdf, ec)) {
    throw Error(beside.string(),
                "urdf: names '" + d.urdf + "', not the URDF beside it '" + urdf_path + "'");
  }
  d.urdf = urdf_path;
  return d;
}

}  // namespace samfov
