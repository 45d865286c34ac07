// samfov teleop as a user meets it: the shipped nudge script runs, and each bad input is one
// error line and exit 1.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace {

struct CliRun {
  int rc = -1;
  std::string out;
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(SAMFOV_BINARY_DIR) + "/bin/samfov teleop " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int status = p ? pclose(p) : -1;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const std::string kMission = std::string(SAMFOV_SOURCE_DIR) + "/datasets/missions/peg_in_hole.yaml";

TEST(TeleopCli, ShippedNudgeScriptRuns) {
  const auto out = std::filesystem::temp_directory_path() / "samfov_teleop_cli_nudge";
  std::filesystem::remove_all(out);
  const CliRun r = run(kMission + " --input script " + SAMFOV_SOURCE_DIR +
                       "/datasets/teleop/examples/nudge.csv --fast --quiet --out " + out.string());
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("stop at"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(out / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "log.csv"));
  EXPECT_TRUE(std::filesystem::exists(out / "events.jsonl"));
}

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(TeleopCli, RecordedInputReplaysTheSameSession) {
  const auto dir = std::filesystem::temp_directory_path() / "samfov_teleop_cli_record";
  std::filesystem::remove_all(dir);
  const std::string common = kMission + " --fast --quiet --no-plot --duration 4 --out ";
  const CliRun a =
      run(common + (dir / "a").string() + " --input script " + SAMFOV_SOURCE_DIR +
          "/datasets/teleop/examples/nudge.csv --record-input " + (dir / "input.csv").string());
  ASSERT_EQ(a.rc, 0) << a.out;
  const CliRun b =
      run(common + (dir / "b").string() + " --input script " + (dir / "input.csv").string());
  ASSERT_EQ(b.rc, 0) << b.out;
  const std::string log_a = readFile(dir / "a" / "log.csv"),
                    log_b = readFile(dir / "b" / "log.csv");
  EXPECT_GT(log_a.size(), 10000u);
  EXPECT_EQ(log_a, log_b);  // fast mode is deterministic: the replay is the session
}

TEST(TeleopCli, BadInputsAreOneLineErrors) {
  const std::pair<std::string, std::string> cases[] = {
      {kMission, "no input"},
      {kMission + " --input joystick", "expected 'sdl', 'web' or 'script FILE'"},
      {kMission + " --input script /nonexistent.csv --fast", "/nonexistent.csv"},
      {kMission + " --input script", "expected 'script FILE'"},
      {kMission + " --input web", "needs --http"},
      {kMission + " --http 127.0.0.1:99999", "--http"},
      {kMission + " --http :0 --fast", "--fast"},
      {kMission + " --input script x.csv --frame sideways", "--frame"},
      {kMission + " --input script x.csv --config /nonexistent.yaml", "/nonexistent.yaml"},
      {"/nonexistent_mission.yaml --input sdl", "/nonexistent_mission.yaml"},
  };
  for (const auto& [args, expected] : cases) {
    const CliRun r = run(args);
    EXPECT_EQ(r.rc, 1) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("samfov teleop: error:"), std::string::npos) << args << "\n" << r.out;
    // One line.
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << "\n" << r.out;
  }
}

}  // namespace
