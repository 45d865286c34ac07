// `samfov run` at its boundary: bad mission files and options give one clear error line and exit
// 1 (never a crash, never a partial run); a short mission that cannot finish writes its whole run
// folder and exits 3.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

using samfov::testing::slurp;
using Outcome = samfov::testing::CliOutcome;

class RunCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("samfov_run_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  Outcome run(const std::string& args) { return samfov::testing::runSamfov("run " + args, dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path dir_;
};

TEST_F(RunCli, BadMissionFilesGiveOneErrorLine) {
  const std::string scene = std::string(SAMFOV_SOURCE_DIR) + "/models/scene.yaml";
  const struct {
    std::string text;
    std::string expect;
  } cases[] = {
      {"timeout_s: 10\nfov: {enabeld: true}\n", "enabeld"},
      {"insertion: {max_force_N: -2}\n", "max_force_N"},
      {"scene: missing.yaml\n", "missing.yaml"},
      {"initial_q_deg: [0, 0, 0]\n", "initial_q_deg"},
      {"initial_q_deg: [0, 500, 0, 0, 0, 0, 0, 0]\n", "initial_q_deg[1]"},
      {"mode: [torque\n", "bad.yaml"},
      {"cameras: {cam0: {calibration: " + scene + "}}\n", "scene.yaml"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    const Outcome o = run(write("bad.yaml", c.text) + " --out " + (dir_ / "out").string());
    EXPECT_EQ(o.exit_code, 1);
    EXPECT_NE(o.err.find(c.expect), std::string::npos) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  }
  const Outcome missing = run((dir_ / "nope.yaml").string() + " --out " + (dir_ / "o").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.yaml"), std::string::npos);
}

TEST_F(RunCli, AMissionThatTimesOutStillWritesItsFolder) {
  const std::string mission = write(
      "short.yaml", "scene: " + std::string(SAMFOV_SOURCE_DIR) +
                        "/models/scene.yaml\ntimeout_s: 1.5\ncameras: {cam0: {supersample: 1}, "
                        "cam1: {supersample: 1}}\n");
  const fs::path out = dir_ / "run";
  const Outcome o = run(mission + " --out " + out.string() + " --no-plot --quiet");
  EXPECT_EQ(o.exit_code, 3) << o.err;
  EXPECT_NE(o.out.find("FAILED"), std::string::npos);
  EXPECT_NE(o.out.find("timeout"), std::string::npos);
  for (const char* f : {"log.csv", "events.jsonl", "summary.json", "run.mp4"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const std::string summary = slurp(out / "summary.json");
  EXPECT_NE(summary.find("\"success\": false"), std::string::npos);
  EXPECT_NE(summary.find("\"stage_times_s\""), std::string::npos);
}

}  // namespace
