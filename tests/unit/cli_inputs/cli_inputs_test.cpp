// Issue 14: the classes of bad input, through every subcommand of the built CLI. Each bad input
// gives exit 1 and exactly one error line that names the file or the option, never CLI11's own
// exit codes or "internal error"; `samfov detect` reports a bad image and goes on with the rest.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli_runner.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;
using testing::CliOutcome;
using testing::runSamfov;

const std::string kSource = SAMFOV_SOURCE_DIR;
const std::string kScenario = kSource + "/datasets/scenarios/fig3_torque.yaml";
const std::string kMission = kSource + "/datasets/missions/peg_in_hole.yaml";
const std::string kTarget = kSource + "/calib/targets/samfov_aprilgrid_6x6.yaml";
const std::string kCam0 = kSource + "/calib/cam0.yaml";
const std::string kCam1 = kSource + "/calib/cam1.yaml";
const std::string kImage =
    kSource + "/datasets/recordings/yaw_reveal/cam0/data/1000000000000000000.png";

/// Single-quoted for the shell (the paths have spaces).
std::string sq(const std::string& s) { return "'" + s + "'"; }

int lineCount(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

class CliInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    // The runner's scratch folder (no spaces: it holds the captured output), and the inputs in
    // a folder with a space in its name, so every input path below has one.
    scratch_ = fs::path(SAMFOV_BINARY_DIR) / "tests" / "cli_inputs" /
               ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(scratch_);
    inputs_ = scratch_ / "bad inputs";
    fs::create_directories(inputs_ / "a folder");
    folder_ = (inputs_ / "a folder").string();
    empty_ = write("empty file", "");
    std::string garbage;
    for (int i = 0; i < 512; ++i) garbage.push_back(static_cast<char>((i * 131 + 7) % 256));
    garbage_ = write("garbage.bin", garbage);
    // Relative outputs (--out r) land in the scratch folder, should a case get that far.
    previous_dir_ = fs::current_path();
    fs::current_path(scratch_);
  }
  void TearDown() override { fs::current_path(previous_dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(inputs_ / name, std::ios::binary) << text;
    return (inputs_ / name).string();
  }
  CliOutcome run(const std::string& args) { return runSamfov(args, scratch_); }

  /// Exit 1, one line on stderr of the form "samfov ...: error: ...", naming every `mentions`.
  void expectOneErrorLine(const std::string& args, std::initializer_list<std::string> mentions) {
    SCOPED_TRACE("samfov " + args);
    const CliOutcome o = run(args);
    EXPECT_EQ(o.exit_code, 1) << o.err;
    EXPECT_EQ(lineCount(o.err), 1) << o.err;
    EXPECT_EQ(o.err.rfind("samfov", 0), 0u) << o.err;
    EXPECT_NE(o.err.find(": error: "), std::string::npos) << o.err;
    EXPECT_EQ(o.err.find("internal error"), std::string::npos) << o.err;
    for (const std::string& m : mentions) EXPECT_NE(o.err.find(m), std::string::npos) << o.err;
  }

  fs::path scratch_, inputs_, previous_dir_;
  std::string folder_, empty_, garbage_;
};

// Every subcommand that takes options, as `samfov <path>` (nested ones included).
const std::vector<std::string> kCommands = {"calib intrinsics",
                                            "calib hand-eye",
                                            "calib eye-to-hand",
                                            "detect",
                                            "eval",
                                            "fov",
                                            "model",
                                            "render",
                                            "run",
                                            "sim"};

struct NumericOption {
  std::string command, name, type, line;
};

// The numeric options in `samfov <command> --help`: CLI11 prints "--name TYPE:..." for each.
std::vector<NumericOption> numericOptions(const std::string& command, const fs::path& scratch) {
  const CliOutcome help = runSamfov(command + " --help", scratch);
  EXPECT_EQ(help.exit_code, 0) << command;
  std::vector<NumericOption> options;
  std::istringstream lines(help.out);
  std::string line;
  const std::regex option(R"(^\s+(?:-\w,)?(--[\w-]+)\s+(FLOAT|INT|UINT)\b)");
  while (std::getline(lines, line)) {
    std::smatch m;
    if (std::regex_search(line, m, option)) options.push_back({command, m[1], m[2], line});
  }
  return options;
}

TEST_F(CliInputs, EveryNumericOptionStatesItsRangeAndRefusesNaN) {
  int checked = 0;
  for (const std::string& command : kCommands) {
    for (const NumericOption& o : numericOptions(command, scratch_)) {
      SCOPED_TRACE(command + " " + o.name);
      // The range is in --help ("FLOAT:in (0, 100]").
      EXPECT_TRUE(o.line.find(":in [") != std::string::npos ||
                  o.line.find(":in (") != std::string::npos)
          << "no documented range: " << o.line;
      expectOneErrorLine(command + " " + o.name + " nan", {o.name});
      expectOneErrorLine(command + " " + o.name + " 1e999", {o.name});
      expectOneErrorLine(command + " " + o.name + " -1e12", {o.name});
      ++checked;
    }
  }
  EXPECT_GE(checked, 25);  // 28 numeric options when this test was written
}

TEST_F(CliInputs, KnownNumericExamples) {
  const std::string he = "calib hand-eye --poses x.csv --target " + sq(kTarget) + " --camera " +
                         sq(kCam1) + " --out o.yaml ";
  expectOneErrorLine(he + "--pixel-sigma -1", {"--pixel-sigma", "(0, 100]"});
  expectOneErrorLine(he + "--robot-sigma-deg nan", {"--robot-sigma-deg", "not finite"});
  expectOneErrorLine(he + "--robot-sigma-m -0.001", {"--robot-sigma-m"});
  expectOneErrorLine("detect --tag-size 0 " + sq(kImage), {"--tag-size"});
  expectOneErrorLine("detect --threads 0 " + sq(kImage), {"--threads"});
  expectOneErrorLine("render --camera cam0 --out x.png --noise nan", {"--noise"});
  expectOneErrorLine("fov " + sq(kScenario) + " --sweep inf", {"--sweep"});
  expectOneErrorLine("run " + sq(kMission) + " --out r --seed -1", {"--seed"});
  expectOneErrorLine("run " + sq(kMission) + " --out r --seed 99999999999999999999", {"--seed"});
  expectOneErrorLine("eval --jobs 0 x --out y", {"--jobs"});
  expectOneErrorLine("sim " + sq(kScenario) + " --out r --record-png-level 10",
                     {"--record-png-level"});
}

// --hold-ee-yaw used NaN for "not given", so `--hold-ee-yaw nan` printed the unheld state, rc 0.
TEST_F(CliInputs, HoldEeYawNanIsAnError) {
  expectOneErrorLine("model --hold-ee-yaw nan", {"--hold-ee-yaw"});
  expectOneErrorLine("model --hold-ee-yaw 1e6", {"--hold-ee-yaw"});
  const CliOutcome given = run("model --q-only --deg --q '0 10 20 0 -60 0 40 0' --hold-ee-yaw 30");
  EXPECT_EQ(given.exit_code, 0) << given.err;
  EXPECT_EQ(given.out.rfind("30", 0), 0u) << given.out;  // the base yaw, in degrees
  const CliOutcome absent = run("model --q-only --deg --q '0 10 20 0 -60 0 40 0'");
  EXPECT_EQ(absent.exit_code, 0) << absent.err;
  EXPECT_EQ(absent.out.rfind("0 ", 0), 0u) << absent.out;
}

TEST_F(CliInputs, ParseErrorsExitOneAndHelpExitsZero) {
  expectOneErrorLine("model --no-such-option", {"--no-such-option"});
  expectOneErrorLine("", {"subcommand"});
  expectOneErrorLine("render --camera cam0", {"--out"});  // a required option (CLI11 used 106)
  expectOneErrorLine("model --q", {"--q"});
  for (const std::string& command : kCommands) {
    const CliOutcome help = run(command + " --help");
    EXPECT_EQ(help.exit_code, 0) << command;
    EXPECT_TRUE(help.err.empty()) << help.err;
  }
  EXPECT_EQ(run("--version").exit_code, 0);
}

// A directory, an empty file or binary garbage where each subcommand expects a file.
TEST_F(CliInputs, EveryFileOptionRefusesADirectoryWithOneLine) {
  const std::string dir = sq(folder_);
  const std::string he =
      "calib hand-eye --target " + sq(kTarget) + " --camera " + sq(kCam1) + " --out o.yaml ";
  const std::vector<std::string> cases = {
      "model --urdf " + dir,
      "sim " + dir + " --out r",
      "sim " + sq(kScenario) + " --out r --urdf " + dir,
      "sim " + sq(kScenario) + " --out r --gains " + dir,
      "run " + dir + " --out r",
      "run " + sq(kMission) + " --out r --gains " + dir,
      "run " + sq(kMission) + " --out r --urdf " + dir,
      "fov " + sq(kScenario) + " --targets " + dir,
      "fov " + sq(kScenario) + " --calib " + dir,
      "fov " + sq(kScenario) + " --config " + dir,
      "fov " + sq(kScenario) + " --scene " + dir,
      "fov " + sq(kScenario) + " --urdf " + dir,
      "render --camera cam0 --out x.png --calib " + dir,
      "render --camera cam0 --out x.png --scene " + dir,
      "render --camera cam0 --out x.png --urdf " + dir,
      "detect --camera " + dir + " " + sq(kImage),
      "detect --camera " + sq(kCam0) + " --scene " + dir + " " + sq(kImage),
      "calib intrinsics --images " + sq(kSource + "/calib") + " --out o.yaml --target " + dir,
      he + "--poses " + dir,  // a dataset folder without cam1/data.csv
      "calib hand-eye --target " + sq(kTarget) + " --out o.yaml --poses x --camera " + dir,
      "eval " + sq(kSource + "/datasets/recordings/yaw_reveal") + " --out e --scene " + dir,
  };
  for (const std::string& args : cases) expectOneErrorLine(args, {"a folder"});
  for (const std::string& bad : {empty_, garbage_}) {
    const std::string file = sq(bad);
    for (const std::string& args :
         {"model --urdf " + file, "sim " + file + " --out r", "run " + file + " --out r",
          "fov " + sq(kScenario) + " --targets " + file,
          "fov " + sq(kScenario) + " --calib " + file,
          "render --camera cam0 --out x.png --calib " + file,
          "calib intrinsics --images " + sq(kSource + "/calib") + " --out o.yaml --target " +
              file}) {
      expectOneErrorLine(args, {fs::path(bad).filename().string()});
    }
  }
}

TEST_F(CliInputs, DuplicateYamlKeyIsNamed) {
  std::ifstream in(kScenario);
  std::stringstream text;
  text << in.rdbuf();
  const std::string scenario = write("dup scenario.yaml", text.str() + "\nduration_s: 1\n");
  expectOneErrorLine("sim " + sq(scenario) + " --out r", {"duration_s", "duplicate key"});
  std::ifstream cam(kCam0);
  std::stringstream cam_text;
  cam_text << cam.rdbuf();
  const std::string camera = write("dup cam.yaml", cam_text.str() + "image_height: 10\n");
  expectOneErrorLine("detect --camera " + sq(camera) + " " + sq(kImage),
                     {"image_height", "duplicate key"});
}

TEST_F(CliInputs, NonPhysicalUrdfIsRefused) {
  std::ifstream in(kSource + "/models/sam.urdf");
  std::stringstream text;
  text << in.rdbuf();
  std::string urdf = text.str();
  urdf.replace(urdf.find("<mass value=\"1.1\"/>"), 19, "<mass value=\"nan\"/>");
  expectOneErrorLine("model --urdf " + sq(write("nan mass.urdf", urdf)),
                     {"nan mass.urdf", "lwr_link_6"});
  std::string negative = text.str();
  negative.replace(negative.find("ixx=\"2.2\""), 9, "ixx=\"-2.2\"");
  expectOneErrorLine(
      "render --camera cam0 --out x.png --urdf " + sq(write("negative.urdf", negative)),
      {"negative.urdf", "platform", "positive definite"});
}

// Finite but huge numbers that overflowed downstream, with rc 0: a floor of 1e300 m, a joint
// rate of 1e308 (the Coriolis terms became inf).
TEST_F(CliInputs, HugeFiniteNumbersAreRefused) {
  std::ifstream in(kSource + "/models/scene.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string scene = text.str();
  scene.replace(scene.find("size_m: [6.0, 6.0]"), 18, "size_m: [1e300, 6.0]");
  expectOneErrorLine(
      "render --camera cam0 --out x.png --scene " + sq(write("huge floor.yaml", scene)),
      {"huge floor.yaml", "floor.size_m"});
  expectOneErrorLine("model --qd '1e308 0 0 0 0 0 0 0'", {"--qd", "1e308"});
  expectOneErrorLine("model --allow-outside-limits --q '1e300 0 0 0 0 0 0 0'", {"--q"});
}

TEST_F(CliInputs, HugeCalibrationTargetIsRefused) {
  const std::string target =
      write("huge target.yaml",
            "type: aprilgrid\nrows: 65536\ncols: 65536\ntag_size_m: 0.02\nspacing_ratio: 0.3\n");
  expectOneErrorLine(
      "calib intrinsics --images " + sq(kImage) + " --out o.yaml --target " + sq(target),
      {"huge target.yaml", "rows"});
}

// "One error line per bad image, the rest go on" (README, samfov detect): a directory, an empty
// file, garbage and a missing file between two good images.
TEST_F(CliInputs, DetectBatchGoesOnPastBadImages) {
  const std::string good_copy = (inputs_ / "good copy.png").string();
  fs::copy_file(kImage, good_copy);
  const std::string batch = sq(folder_) + " " + sq(kImage) + " " + sq(empty_) + " " + sq(garbage_) +
                            " " + sq((inputs_ / "missing.png").string()) + " " + sq(good_copy);
  const CliOutcome text = run("detect " + batch);
  EXPECT_EQ(text.exit_code, 1);
  EXPECT_EQ(lineCount(text.err), 4) << text.err;
  EXPECT_EQ(text.err.find("internal error"), std::string::npos) << text.err;
  for (const char* name : {"a folder", "empty file", "garbage.bin", "missing.png"}) {
    EXPECT_NE(text.err.find(name), std::string::npos) << name << "\n" << text.err;
  }
  EXPECT_NE(text.out.find(kImage + ": 1280x960"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("good copy.png: 1280x960"), std::string::npos) << text.out;

  const CliOutcome json = run("detect --json " + batch);
  EXPECT_EQ(json.exit_code, 1);
  EXPECT_EQ(lineCount(json.out), 6) << json.out;  // one JSON line per image, good or bad
  EXPECT_EQ(std::count(json.out.begin(), json.out.end(), '"') > 0, true);
  EXPECT_NE(json.out.find("\"detections\""), std::string::npos);
}

}  // namespace
}  // namespace samfov
