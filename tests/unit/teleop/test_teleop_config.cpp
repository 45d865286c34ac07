// The teleop file: the shipped default loads and matches the code's defaults; each bad key is
// an error that names the file and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "samfov/core/error.hpp"
#include "samfov/teleop/teleop_config.hpp"

namespace samfov::teleop {
namespace {

std::string writeFile(const std::string& name, const std::string& text) {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("samfov_teleop_cfg_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

TEST(TeleopConfig, ShippedDefaultMatchesTheCode) {
  const TeleopConfig file = loadTeleopConfig(SAMFOV_SOURCE_DIR "/models/teleop/default.yaml");
  const TeleopConfig code;
  EXPECT_EQ(file.twist_frame, code.twist_frame);
  EXPECT_EQ(file.fov_drives_yaw, code.fov_drives_yaw);
  EXPECT_EQ(file.input_timeout_s, code.input_timeout_s);
  EXPECT_EQ(file.limits.linear_speed_m_s, code.limits.linear_speed_m_s);
  EXPECT_EQ(file.limits.linear_accel_m_s2, code.limits.linear_accel_m_s2);
  EXPECT_EQ(file.limits.angular_speed_rad_s, code.limits.angular_speed_rad_s);
  EXPECT_EQ(file.limits.yaw_rate_rad_s, code.limits.yaw_rate_rad_s);
  EXPECT_EQ(file.limits.workspace_min, code.limits.workspace_min);
  EXPECT_EQ(file.limits.workspace_max, code.limits.workspace_max);
  EXPECT_EQ(file.fixture.capture_radius_m, code.fixture.capture_radius_m);
  EXPECT_EQ(file.fixture.max_speed_m_s, code.fixture.max_speed_m_s);
}

TEST(TeleopConfig, BadFilesNameTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"twist_frame: sideways\n", "twist_frame"},
      {"yaw: joystick\n", "yaw"},
      {"input_timeout_s: -1\n", "input_timeout_s"},
      {"limits: {linear_speed_m_s: .nan}\n", "limits.linear_speed_m_s"},
      {"limits: {top_speed: 1}\n", "top_speed"},
      {"workspace: {min_m: [0, 0, 1], max_m: [1, 1, 0.5]}\n", "workspace"},
      {"fixture: {capture_radius_m: 0}\n", "fixture.capture_radius_m"},
      {"unknown: 1\n", "unknown"},
      {"[1, 2]\n", "expected a map"},
  };
  int i = 0;
  for (const auto& [text, key] : cases) {
    const std::string path = writeFile("bad" + std::to_string(i++) + ".yaml", text);
    try {
      loadTeleopConfig(path);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(key), std::string::npos) << what;
    }
  }
  EXPECT_THROW(loadTeleopConfig("/nonexistent/teleop.yaml"), Error);
}

}  // namespace
}  // namespace samfov::teleop
