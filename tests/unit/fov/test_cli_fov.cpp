// samfov fov as a user runs it: the JSON it prints, a detect line as targets, and one error line
// with a non-zero exit for each kind of bad input.
#include <gtest/gtest.h>

#include <fstream>

#include "perception/cli_run.hpp"

namespace samfov {
namespace {

const std::string kSrc = SAMFOV_SOURCE_DIR;
const std::string kStart = "--q \"0 0 -16.2 0 68.3 0 84.5 0\" --deg";

std::string tempFile(const std::string& name, const std::string& text) {
  const std::string path = std::string(SAMFOV_BINARY_DIR) + "/tests/cli_fov_" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(CliFov, PrintsOneJsonObjectWithTheResultAndTheSweep) {
  const test::CliRun run = test::runSamfov("fov " + kStart + " --sweep 10 --json", "cli_fov_json");
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  ASSERT_EQ(run.lines.size(), 1u);
  const nlohmann::json& j = run.lines[0];
  for (const char* key :
       {"status", "psi_star_deg", "q_star", "score", "terms", "score_current", "terms_current",
        "features", "joystick", "evaluations", "solve_ms", "sweep"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["q_star"].size(), 8u);
  EXPECT_GT(j["score"].get<double>(), j["score_current"].get<double>());
  EXPECT_EQ(j["features"].size(), 37u);
  // The sweep agrees with the result at the current yaw, and psi* beats its best sample but
  // for a step of the `hidden` term between sweep samples.
  double best = -1e300;
  for (const auto& s : j["sweep"]) {
    if (!s["feasible"]) continue;
    best = std::max(best, s["score"].get<double>());
    if (std::abs(s["psi_deg"].get<double>()) < 1e-9) {
      EXPECT_NEAR(s["score"].get<double>(), j["score_current"].get<double>(), 1e-9);
    }
  }
  EXPECT_GE(j["score"].get<double>(), best - 0.3);
  bool named = false;
  for (const auto& f : j["features_current"]) named = named || f["occluded_by"].is_string();
  EXPECT_TRUE(named) << "the arm hides features at the start and is named";
}

TEST(CliFov, TakesTargetsFromADetectLine) {
  const std::string line =
      R"({"image":"x.png","box":{"T_W_O":[[1,0,0,0.35],[0,1,0,0],[0,0,1,0.3],[0,0,0,1]]},)"
      R"("hole":{"found":true,"center_W":[0.35,0,0.3],"axis_W":[0,0,1]}})";
  const test::CliRun run = test::runSamfov(
      "fov " + kStart + " --targets " + tempFile("detect.json", line + "\n") + " --json",
      "cli_fov_targets");
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_EQ(run.lines.at(0)["status"], "ok");
  EXPECT_EQ(run.lines.at(0)["features"].size(), 37u);
}

TEST(CliFov, BadInputGivesOneErrorLineAndANonZeroExit) {
  struct Case {
    std::string args;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {"fov --q \"0 0 0\"", "--q"},
      {"fov --q \"0 0 x 0 0 0 0 0\"", "--q"},
      {"fov", "SCENARIO"},
      {"fov " + kStart + " --targets " + tempFile("empty.json", "{\"image\":\"a.png\"}\n"),
       "no targets"},
      {"fov " + kStart + " --targets " + tempFile("garbage.json", "not json\n"), "JSON"},
      {"fov " + kStart + " --config " + tempFile("bad.yaml", "weights: {hiden: 1}\n"), "hiden"},
      {"fov " + kStart + " --calib " +
           tempFile("noext.yaml",
                    "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                    "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n"
                    "   dt: d\n   data: [500, 0, 319.5, 0, 500, 239.5, 0, 0, 1]\n"
                    "distortion_coefficients: !!opencv-matrix\n   rows: 1\n"
                    "   cols: 5\n   dt: d\n   data: [0, 0, 0, 0, 0]\n"),
       "T_B_C"},
      {"fov " + kStart + " --joystick-frame sideways", "--joystick-frame"},
      {"fov " + kStart + " --sweep -1", "--sweep"},
      {"fov --q \"0 0 -16.2 0 68.3 0 84.5 400\" --deg", "limits"},
  };
  for (const Case& c : cases) {
    const test::CliRun run = test::runSamfov(c.args, "cli_fov_bad");
    EXPECT_NE(run.exit_code, 0) << c.args;
    EXPECT_NE(run.stderr_text.find(c.needle), std::string::npos) << c.args << "\n"
                                                                 << run.stderr_text;
    EXPECT_EQ(std::count(run.stderr_text.begin(), run.stderr_text.end(), '\n'), 1)
        << c.args << "\n"
        << run.stderr_text;
  }
}

}  // namespace
}  // namespace samfov
