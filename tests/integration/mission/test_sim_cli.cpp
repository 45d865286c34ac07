// `samfov sim` end to end: a short run writes log.csv, summary.json and the plots; bad scenario
// files give one clear error line and a non-zero exit.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

using samfov::testing::slurp;
using Outcome = samfov::testing::CliOutcome;

Outcome runSim(const std::string& args, const fs::path& dir) {
  return samfov::testing::runSamfov("sim " + args, dir);
}

class SimCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("samfov_sim_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }

  void expectOneLineError(const std::string& yaml, const std::string& needle) {
    const fs::path file = write("bad.yaml", yaml);
    const Outcome o = runSim(file.string() + " --out " + (dir_ / "run").string(), dir_);
    EXPECT_NE(o.exit_code, 0) << yaml;
    EXPECT_NE(o.err.find(needle), std::string::npos) << o.err;
    EXPECT_NE(o.err.find(file.string()), std::string::npos) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_FALSE(fs::exists(dir_ / "run" / "log.csv"));
  }

  fs::path dir_;
};

TEST_F(SimCli, ShortRunWritesLogSummaryAndPlots) {
  const fs::path file = write("short.yaml",
                              "mode: torque\nduration_s: 1.5\nbase_yaw_target_deg: 10\n"
                              "yaw_step_at_s: 0.5\nlog_decimation: 10\n");
  const fs::path run = dir_ / "run";
  const Outcome o = runSim(file.string() + " --out " + run.string(), dir_);
  ASSERT_EQ(o.exit_code, 0) << o.err;
  ASSERT_TRUE(fs::exists(run / "log.csv"));
  ASSERT_TRUE(fs::exists(run / "summary.json"));
  EXPECT_TRUE(fs::exists(run / "gains.yaml"));
  EXPECT_TRUE(fs::exists(run / "fig.png")) << o.err;
  EXPECT_TRUE(fs::exists(run / "base_yaw.png"));
  EXPECT_TRUE(fs::exists(run / "ee_pos_dev.png"));
  EXPECT_TRUE(fs::exists(run / "ee_rot_dev.png"));
  EXPECT_TRUE(fs::exists(run / "platform_tilt.png"));  // the realistic truth's platform swings
  // 1.5 s at 1 kHz, one row every 10 steps, plus the header.
  const std::string log = slurp(run / "log.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 151);
  EXPECT_EQ(log.rfind("t [s],q0 [rad],", 0), 0u);
  EXPECT_NE(log.find(",platform_roll [rad],platform_pitch [rad]\n"), std::string::npos);
  const std::string summary = slurp(run / "summary.json");
  for (const char* key : {"\"ee_pos_dev_max_m\"", "\"yaw_settle_time_s\"", "\"real_time_factor\"",
                          "\"status_counts\"", "\"tau_abs_max\"", "\"ee_pos_coupling_max_m\"",
                          "\"platform_roll_max_deg\""}) {
    EXPECT_NE(summary.find(key), std::string::npos) << key;
  }
  EXPECT_NE(o.out.find("real time"), std::string::npos) << o.out;
}

// The console prints the figures that fit the scenario: for a moving tool the tracking error
// (not the commanded motion as a "deviation"), for a held yaw no step response; every note
// (here the clamped yaw target) is printed.
TEST_F(SimCli, ConsoleFiguresFitTheScenario) {
  const fs::path moving = write("moving.yaml",
                                "mode: torque\nduration_s: 1.2\nsim: {ideal: true}\n"
                                "ee_target: {xyz: [0.40, 0.02, 0.40], rpy_deg: [180, 0, 0], "
                                "start_s: 0.1, duration_s: 0.8}\n");
  const Outcome o =
      runSim(moving.string() + " --no-plot --quiet --out " + (dir_ / "m").string(), dir_);
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("EE tracking error (true tool tip vs the moving reference, in W)"),
            std::string::npos)
      << o.out;
  EXPECT_EQ(o.out.find("EE deviation"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("yaw: held (no yaw step)"), std::string::npos) << o.out;
  EXPECT_EQ(o.out.find("settle"), std::string::npos) << o.out;
  EXPECT_NE(slurp(dir_ / "m" / "summary.json").find("\"ee_reference\": \"moving\""),
            std::string::npos);

  const fs::path clamped = write("clamped.yaml",
                                 "mode: torque\nduration_s: 0.3\nsim: {ideal: true}\n"
                                 "base_yaw_target_deg: 179\nyaw_step_at_s: 0.1\n");
  const Outcome c =
      runSim(clamped.string() + " --no-plot --quiet --out " + (dir_ / "c").string(), dir_);
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("note: base_yaw_target_deg 179 clamped to"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("EE deviation from the pose at 0.10 s (in W)"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("EE coupling deviation"), std::string::npos) << c.out;
}

TEST_F(SimCli, UnknownKeyIsNamed) { expectOneLineError("mode: torque\nyaw_deg: 50\n", "yaw_deg"); }

TEST_F(SimCli, WrongCountIsNamed) {
  expectOneLineError("initial_q_deg: [0, 0, -20, 0, 40, 0, 60]\n", "expected 8 values, got 7");
}

TEST_F(SimCli, NanIsRejected) {
  expectOneLineError("base_yaw_target_deg: .nan\n", "base_yaw_target_deg");
}

TEST_F(SimCli, JointLimitIsChecked) {
  expectOneLineError("initial_q_deg: [0, 0, -20, 0, 140, 0, 60, 0]\n", "initial_q_deg[4]");
}

TEST_F(SimCli, MissingFileIsNamed) {
  const std::string missing = (dir_ / "nope.yaml").string();
  const Outcome o = runSim(missing + " --out " + (dir_ / "run").string(), dir_);
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.err.find(missing), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("cannot open"), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
}

}  // namespace
