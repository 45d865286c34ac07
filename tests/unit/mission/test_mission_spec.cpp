// Mission files: the shipped missions load, defaults are documented values, unknown keys and bad
// values are refused with the file and the field named, and --seed re-seeds every source.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "samfov/core/error.hpp"
#include "samfov/mission/mission_spec.hpp"

namespace samfov::mission {
namespace {

std::string errorOf(const std::string& text) {
  try {
    parseMission(yaml::loadString(text, "m.yaml"));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(MissionSpec, ShippedMissionsLoad) {
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(SAMFOV_SOURCE_DIR) + "/datasets/missions")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const MissionSpec m = loadMission(entry.path().string());
    EXPECT_TRUE(std::filesystem::exists(m.scene_path));
    EXPECT_TRUE(std::filesystem::exists(m.cam0.calibration_path));
    EXPECT_GT(m.timeout_s, 0.0);
  }
}

TEST(MissionSpec, Defaults) {
  const MissionSpec m = parseMission(yaml::loadString("{}", "m.yaml"));
  EXPECT_TRUE(m.fov.enabled);
  EXPECT_DOUBLE_EQ(m.fov.rate_hz, 10.0);
  EXPECT_DOUBLE_EQ(m.camera_rate_hz, 30.0);
  EXPECT_EQ(m.robot.mode, BaseMode::kTorque);
  EXPECT_DOUBLE_EQ(m.insertion.depth_fraction, 0.9);
  EXPECT_DOUBLE_EQ(m.calibration_error.rotation_deg, 0.0);
}

TEST(MissionSpec, RefusesUnknownAndBadKeys) {
  EXPECT_NE(errorOf("{timeot_s: 3}").find("timeot_s"), std::string::npos);
  EXPECT_NE(errorOf("{insertion: {max_force: 3}}").find("max_force"), std::string::npos);
  EXPECT_NE(errorOf("{fov: {rate_hz: -1}}").find("rate_hz"), std::string::npos);
  EXPECT_NE(errorOf("{mode: velocity}").find("mode"), std::string::npos);
  EXPECT_NE(errorOf("{scene: /nonexistent.yaml}").find("does not exist"), std::string::npos);
  EXPECT_NE(errorOf("{cameras: {cam2: {}}}").find("cam2"), std::string::npos);
  EXPECT_NE(
      errorOf("{insertion: {align_height_m: 0.2, approach_height_m: 0.1}}").find("align_height_m"),
      std::string::npos);
  EXPECT_NE(errorOf("{seed: -3}").find("seed"), std::string::npos);
  EXPECT_NE(errorOf("{timeout_s: .nan}").find("timeout_s"), std::string::npos);
  for (const char* text : {"[1, 2]", "{cameras: 3}", "{calibration_error: {rotation_deg: 90}}"}) {
    EXPECT_FALSE(errorOf(text).empty()) << text;
  }
  // Every message names the file.
  EXPECT_NE(errorOf("{timeot_s: 3}").find("m.yaml"), std::string::npos);
}

TEST(MissionSpec, SeedReseedsEverySource) {
  MissionSpec a = parseMission(yaml::loadString("{seed: 4}", "m.yaml"));
  MissionSpec b = a;
  applySeed(b, 5);
  EXPECT_EQ(b.seed, 5u);
  EXPECT_NE(a.robot.noise.seed, b.robot.noise.seed);
  EXPECT_NE(a.robot.model_error.seed, b.robot.model_error.seed);
  EXPECT_NE(a.robot.truth.imu_seed, b.robot.truth.imu_seed);
  applySeed(b, 4);
  EXPECT_EQ(a.robot.noise.seed, b.robot.noise.seed);
}

}  // namespace
}  // namespace samfov::mission
