#include "samfov/mission/mission_spec.hpp"


#include "samfov/core/error.hpp"
#include "samfov/mission/yaml_file_path.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/default_camera_path.hpp"

namespace samfov::mission {
namespace {

double positive(const yaml::Node& node, const char* key, double fallback) {
  if (!node.has(key)) return fallback;
  const double value = node[key].asDouble();
  if (!(value > 0.0)) node[key].fail("expected a positive number, got " + std::to_string(value));
  return value;
}

double nonNegative(const yaml::Node& node, const char* key, double fallback) {
  if (!node.has(key)) return fallback;
  const double value = node[key].asDouble();
  if (value < 0.0) node[key].fail("expected a number >= 0, got " + std::to_string(value));
  return value;
}

double inRange(const yaml::Node& node, const char* key, double fallback, double lo, double hi) {
  if (!node.has(key)) return fallback;
  const double value = node[key].asDouble();
  if (value < lo || value > hi) {
    node[key].fail("expected a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                   "], got " + std::to_string(value));
  }
  return value;
}

void parseCamera(const yaml::Node& node, CameraSensorSpec& cam) {
  if (!node.isMap()) node.fail("expected a map of camera keys");
  node.requireOnlyKeys({"calibration", "exposure_ms", "latency_ms", "noise_std", "supersample"});
  if (node.has("calibration")) cam.calibration_path = existingFilePath(node, "calibration");
  cam.exposure_s = inRange(node, "exposure_ms", cam.exposure_s * 1e3, 0.0, 100.0) * 1e-3;
  cam.latency_s = inRange(node, "latency_ms", cam.latency_s * 1e3, 0.0, 1000.0) * 1e-3;
  cam.noise_std = inRange(node, "noise_std", cam.noise_std, 0.0, 100.0);
  if (node.has("supersample")) {
    cam.supersample = node["supersample"].asInt();
    if (cam.supersample < 1 || cam.supersample > 8) {
      node["supersample"].fail("expected an integer in [1, 8]");
    }
  }
}

}  // namespace

MissionSpec parseMission(const yaml::Node& root) {
  MissionSpec m;
  m.source_file = root.file;
  if (!root.isMap()) root.fail("expected a map of mission keys");
  root.requireOnlyKeys({// shared with scenarios
                        "description", "urdf", "mode", "controller", "initial_q_deg", "admittance",
                        "gains", "model_error", "noise", "sim", "log_decimation", "faults",
                        // the mission's own
                        "scene", "cameras", "camera_rate_hz", "calibration_error", "fov",
                        "insertion", "timeout_s", "lost_timeout_s", "observe_s", "seed", "video",
                        "camera_faults"});
  parseScenarioKeys(root, m.robot);
  if (root.has("camera_faults")) m.camera_faults = parseCameraFaults(root["camera_faults"]);
  m.description = m.robot.description;
  m.scene_path = root.has("scene") ? existingFilePath(root, "scene") : defaultScenePath();
  m.cam0.calibration_path = defaultCameraPath("cam0");
  m.cam1.calibration_path = defaultCameraPath("cam1");
  if (root.has("cameras")) {
    const yaml::Node cams = root["cameras"];
    if (!cams.isMap()) cams.fail("expected a map with cam0 and/or cam1");
    cams.requireOnlyKeys({"cam0", "cam1"});
    if (cams.has("cam0")) parseCamera(cams["cam0"], m.cam0);
    if (cams.has("cam1")) parseCamera(cams["cam1"], m.cam1);
  }
  m.camera_rate_hz = inRange(root, "camera_rate_hz", m.camera_rate_hz, 1.0, 200.0);
  if (root.has("calibration_error")) {
    const yaml::Node e = root["calibration_error"];
    e.requireOnlyKeys({"rotation_deg", "translation_m"});
    m.calibration_error.rotation_deg = inRange(e, "rotation_deg", 0.0, 0.0, 10.0);
    m.calibration_error.translation_m = inRange(e, "translation_m", 0.0, 0.0, 0.1);
  }
  if (root.has("fov")) {
    const yaml::Node f = root["fov"];
    f.requireOnlyKeys({"enabled", "rate_hz", "config"});
    m.fov.enabled = f.getBool("enabled", m.fov.enabled);
    m.fov.rate_hz = inRange(f, "rate_hz", m.fov.rate_hz, 0.1, 100.0);
    if (f.has("config")) m.fov.config_path = existingFilePath(f, "config");
  }
  if (root.has("insertion")) {
    const yaml::Node n = root["insertion"];
    n.requireOnlyKeys({"approach_height_m", "align_height_m", "approach_speed_m_s",
                       "insert_speed_m_s", "max_force_N", "depth_fraction", "align_settle_s",
                       "search_radius_m", "search_pitch_m", "search_speed_m_s", "search_lift_m",
                       "jam_timeout_s", "max_retries", "retract_height_m"});
    InsertionSpec& s = m.insertion;
    s.approach_height_m = inRange(n, "approach_height_m", s.approach_height_m, 0.02, 0.5);
    s.align_height_m = inRange(n, "align_height_m", s.align_height_m, 0.002, 0.2);
    if (s.align_height_m >= s.approach_height_m) {
      n.fail("align_height_m must be below approach_height_m");
    }
    s.approach_speed_m_s = inRange(n, "approach_speed_m_s", s.approach_speed_m_s, 1e-3, 0.5);
    s.insert_speed_m_s = inRange(n, "insert_speed_m_s", s.insert_speed_m_s, 1e-4, 0.1);
    s.max_force_N = inRange(n, "max_force_N", s.max_force_N, 0.5, 100.0);
    s.depth_fraction = inRange(n, "depth_fraction", s.depth_fraction, 0.1, 1.0);
    s.align_settle_s = nonNegative(n, "align_settle_s", s.align_settle_s);
    s.search_radius_m = inRange(n, "search_radius_m", s.search_radius_m, 0.0, 0.03);
    s.search_pitch_m = inRange(n, "search_pitch_m", s.search_pitch_m, 1e-4, 0.01);
    s.search_speed_m_s = inRange(n, "search_speed_m_s", s.search_speed_m_s, 1e-4, 0.05);
    s.search_lift_m = inRange(n, "search_lift_m", s.search_lift_m, 1e-4, 0.02);
    s.jam_timeout_s = positive(n, "jam_timeout_s", s.jam_timeout_s);
    if (n.has("max_retries")) {
      s.max_retries = n["max_retries"].asInt();
      if (s.max_retries < 0 || s.max_retries > 20) n["max_retries"].fail("expected 0..20");
    }
    s.retract_height_m = inRange(n, "retract_height_m", s.retract_height_m, 0.0, 0.5);
  }
  m.timeout_s = inRange(root, "timeout_s", m.timeout_s, 1.0, 3600.0);
  m.lost_timeout_s = positive(root, "lost_timeout_s", m.lost_timeout_s);
  m.observe_s = nonNegative(root, "observe_s", m.observe_s);
  if (root.has("seed")) {
    const int seed = root["seed"].asInt();
    if (seed < 0) root["seed"].fail("expected an integer >= 0");
    m.seed = static_cast<std::uint64_t>(seed);
  }
  if (root.has("video")) {
    const yaml::Node v = root["video"];
    if (v.isMap()) {
      v.requireOnlyKeys({"enabled", "every"});
      m.video = v.getBool("enabled", true);
      if (v.has("every")) {
        m.video_every = v["every"].asInt();
        if (m.video_every < 1) v["every"].fail("expected an integer >= 1");
      }
    } else {
      m.video = v.asBool();
    }
  }
  applySeed(m, m.seed);
  return m;
}

MissionSpec loadMission(const std::string& path) { return parseMission(yaml::loadFile(path)); }

void applySeed(MissionSpec& mission, std::uint64_t seed) {
  mission.seed = seed;
  // Distinct streams per source, all from the one seed.
  mission.robot.noise.seed = seed * 7919 + 1;
  mission.robot.model_error.seed = seed * 7919 + 2;
  mission.robot.truth.imu_seed = seed * 7919 + 3;
}

}  // namespace samfov::mission
