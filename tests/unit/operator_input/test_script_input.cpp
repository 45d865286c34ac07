// ScriptInput: the zero-order hold against a brute-force reference on random scripts, the
// script's start and end, and every class of malformed file naming the file, line and column.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "samfov/core/error.hpp"
#include "samfov/operator_input/script_input.hpp"

namespace samfov::teleop {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path>& scratchDirs() {
  static std::vector<fs::path> dirs;
  return dirs;
}

// Removes the scratch folders when the test program ends.
class RemoveScratch : public testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    for (const fs::path& dir : scratchDirs()) fs::remove_all(dir, ec);
  }
};
testing::Environment* const kRemoveScratch = testing::AddGlobalTestEnvironment(new RemoveScratch);

// One folder per test and process (ctest -j2 runs each TEST as its own process).
fs::path scratch() {
  const testing::TestInfo* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir =
      fs::temp_directory_path() / ("samfov_operator_input_" + std::string(info->test_suite_name()) +
                                   "_" + info->name() + "_" + std::to_string(::getpid()));
  if (fs::create_directories(dir)) scratchDirs().push_back(dir);
  return dir;
}

std::string writeFile(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

std::string errorOf(const std::string& path) {
  try {
    loadInputScript(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The hold by definition: a linear scan for the last row with t_row <= t.
InputReading expected(const std::vector<ScriptRow>& rows, double t, double end_hold_s) {
  InputReading r;
  const ScriptRow* held = nullptr;
  for (const ScriptRow& row : rows) {
    if (row.t_s <= t) held = &row;
  }
  if (held == nullptr) return r;
  r.last_event_s = held->t_s;
  if (t > rows.back().t_s + end_hold_s) return r;
  r.connected = true;
  r.input = held->input;
  return r;
}

void expectSame(const InputReading& a, const InputReading& b, double t) {
  EXPECT_EQ(a.connected, b.connected) << "t = " << t;
  EXPECT_EQ(a.last_event_s, b.last_event_s) << "t = " << t;
  for (int i = 0; i < kAxisCount; ++i) EXPECT_EQ(a.input.axes[i], b.input.axes[i]) << t;
  for (int i = 0; i < kButtonCount; ++i) EXPECT_EQ(a.input.buttons[i], b.input.buttons[i]) << t;
}

TEST(ScriptInput, HoldMatchesALinearScanOnRandomScripts) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    // A random subset of the columns, in a random order.
    std::vector<std::string> names;
    for (const char* n : kAxisNames) names.push_back(n);
    for (const char* n : kButtonNames) names.push_back(n);
    std::shuffle(names.begin(), names.end(), rng);
    names.resize(rng() % (names.size() + 1));
    std::ostringstream csv;
    csv.precision(17);
    csv << (trial % 2 ? "t [s]" : "t");
    for (const std::string& n : names) csv << "," << n;
    csv << "\n";
    std::vector<ScriptRow> rows(1 + rng() % 30);
    double t = trial % 3 == 0 ? 0.0 : unit(rng);
    for (ScriptRow& row : rows) {
      row.t_s = t;
      csv << t;
      for (const std::string& n : names) {
        const auto axis = std::find(kAxisNames.begin(), kAxisNames.end(), n);
        if (axis != kAxisNames.end()) {
          const int a = static_cast<int>(axis - kAxisNames.begin());
          const bool trigger = a == kTriggerLeft || a == kTriggerRight;
          row.input.axes[a] = trigger ? unit(rng) : 2.0 * unit(rng) - 1.0;
          csv << "," << row.input.axes[a];
        } else {
          const int b = static_cast<int>(std::find(kButtonNames.begin(), kButtonNames.end(), n) -
                                         kButtonNames.begin());
          row.input.buttons[b] = rng() % 2 == 1;
          csv << "," << (row.input.buttons[b] ? 1 : 0);
        }
      }
      csv << "\n";
      t += 1e-3 + unit(rng);
    }
    const double end_hold_s = trial % 4 == 0 ? 0.0 : unit(rng);
    ScriptInput script = loadInputScript(
        writeFile("random" + std::to_string(trial) + ".csv", csv.str()), end_hold_s);
    ASSERT_EQ(script.rows().size(), rows.size());
    std::vector<double> queries{rows.front().t_s - 1.0, -std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::infinity(), script.endTime(),
                                std::nextafter(script.endTime(), 1e9)};
    for (const ScriptRow& row : rows) {
      queries.push_back(row.t_s);
      queries.push_back(std::nextafter(row.t_s, -1.0));
      queries.push_back(std::nextafter(row.t_s, 1e9));
    }
    for (int i = 0; i < 200; ++i) queries.push_back((unit(rng) * 1.2 - 0.1) * t);
    std::shuffle(queries.begin(), queries.end(), rng);  // read() needs no order
    for (double q : queries) expectSame(script.read(q), expected(rows, q, end_hold_s), q);
  }
}

TEST(ScriptInput, StartsDisconnectedAndEndsAsARemovedDevice) {
  const std::string path = writeFile("edges.csv",
                                     "t [s],deadman,left_y\n"
                                     "1.0,1,0.5\n"
                                     "2.0,1,-0.5\n"
                                     "3.0,0,0\n");
  ScriptInput script = loadInputScript(path);
  EXPECT_EQ(script.describe(), "script " + path);
  const InputReading before = script.read(0.999);
  EXPECT_FALSE(before.connected);
  EXPECT_EQ(before.last_event_s, -std::numeric_limits<double>::infinity());
  EXPECT_FALSE(before.input.buttons[kDeadman]);

  const InputReading first = script.read(1.0);
  EXPECT_TRUE(first.connected);
  EXPECT_EQ(first.last_event_s, 1.0);
  EXPECT_TRUE(first.input.buttons[kDeadman]);
  EXPECT_EQ(first.input.axes[kLeftY], 0.5);
  EXPECT_EQ(first.input.axes[kLeftX], 0.0);  // a missing column reads 0

  // A gap is an old event, which the loop calls stale; the source does not decide.
  const InputReading gap = script.read(1.9);
  EXPECT_TRUE(gap.connected);
  EXPECT_EQ(gap.last_event_s, 1.0);

  EXPECT_TRUE(script.read(3.0).connected);
  const InputReading after = script.read(3.0 + 1e-9);
  EXPECT_FALSE(after.connected);
  EXPECT_EQ(after.last_event_s, 3.0);
  EXPECT_EQ(script.read(1.5).input.axes[kLeftY], 0.5);  // reading is stateless

  ScriptInput held = loadInputScript(path, 0.5);
  EXPECT_TRUE(held.read(3.5).connected);
  EXPECT_FALSE(held.read(3.5 + 1e-9).connected);
  EXPECT_FALSE(held.read(std::numeric_limits<double>::quiet_NaN()).connected);
}

TEST(ScriptInput, AcceptsCommentsBlankLinesSpacesCrlfAndABom) {
  const std::string path = writeFile("lenient.csv",
                                     "\xEF\xBB\xBF# a comment before the header\r\n"
                                     "\r\n"
                                     " t , trigger_right ,cycle_frame\r\n"
                                     "   # an indented comment\n"
                                     "0, +0.25 ,1\r\n"
                                     "\n"
                                     "0.5,1e-1,0\n"
                                     "1,1,0");  // no final newline
  ScriptInput script = loadInputScript(path);
  ASSERT_EQ(script.rows().size(), 3u);
  EXPECT_EQ(script.rows()[0].input.axes[kTriggerRight], 0.25);
  EXPECT_TRUE(script.rows()[0].input.buttons[kCycleFrame]);
  EXPECT_EQ(script.rows()[1].input.axes[kTriggerRight], 0.1);
  EXPECT_EQ(script.rows()[2].t_s, 1.0);
}

struct BadFile {
  std::string name;
  std::string text;
  int line;
  int column;  // 1-based
  std::string expected;
};

TEST(ScriptInput, EachMalformedFileNamesFileLineAndColumn) {
  const std::string ok_header = "t [s],left_x,trigger_left,deadman\n";
  const std::string ok_row = "0,0,0,0\n";
  const std::vector<BadFile> cases{
      {"unknown_column", "t,left_x,throttle\n0,0,0\n", 1, 3, "an axis"},
      {"duplicate_column", "t,deadman,left_x,deadman\n0,0,0,0\n", 1, 4, "each column once"},
      {"empty_column", "t,left_x,\n0,0,0\n", 1, 3, "an axis"},
      {"no_time_column", "left_x,t\n0,0\n", 1, 1, "the time column"},
      {"time_with_other_unit", "t [ms],left_x\n0,0\n", 1, 1, "the time column"},
      {"too_few_cells", ok_header + ok_row + "1,0,0\n", 3, 4, "4 cells"},
      {"too_many_cells", ok_header + "0,0,0,0,0\n", 2, 5, "4 cells"},
      {"time_decreasing", ok_header + "1,0,0,0\n0.5,0,0,0\n", 3, 1, "previous row's 1 ("},
      {"time_repeated", ok_header + "# c\n1,0,0,0\n1,0,0,0\n", 4, 1, "strictly increase"},
      {"time_negative", ok_header + "-0.1,0,0,0\n", 2, 1, "a finite time >= 0"},
      {"time_nan", ok_header + "nan,0,0,0\n", 2, 1, "a finite time >= 0"},
      {"time_inf", ok_header + ok_row + "inf,0,0,0\n", 3, 1, "a finite time >= 0"},
      {"time_overflow", ok_header + "1e400,0,0,0\n", 2, 1, "a finite time >= 0"},
      {"time_empty", ok_header + ",0,0,0\n", 2, 1, "a finite time >= 0"},
      {"stick_above", ok_header + "0,1.0001,0,0\n", 2, 2, "[-1, 1]"},
      {"stick_below", ok_header + "0,-1.5,0,0\n", 2, 2, "[-1, 1]"},
      {"stick_garbage", ok_header + "0,0.5x,0,0\n", 2, 2, "[-1, 1]"},
      {"stick_hex", ok_header + "0,0x1,0,0\n", 2, 2, "[-1, 1]"},
      {"stick_plus_minus", ok_header + "0,+-1,0,0\n", 2, 2, "[-1, 1]"},
      {"stick_nan", ok_header + "0,NaN,0,0\n", 2, 2, "[-1, 1]"},
      {"stick_inf", ok_header + "0,-inf,0,0\n", 2, 2, "[-1, 1]"},
      {"trigger_negative", ok_header + "0,0,-0.01,0\n", 2, 3, "[0, 1]"},
      {"trigger_above", ok_header + "0,0,1.5,0\n", 2, 3, "[0, 1]"},
      {"button_two", ok_header + "0,0,0,2\n", 2, 4, "0 or 1"},
      {"button_fraction", ok_header + "0,0,0,0.5\n", 2, 4, "0 or 1"},
      {"button_word", ok_header + "0,0,0,true\n", 2, 4, "0 or 1"},
      {"button_empty", ok_header + "0,0,0,\n", 2, 4, "0 or 1"},
      {"binary", ok_header + std::string("0,\x01\xff\0,0,0\n", 10), 2, 2, "[-1, 1]"},
      {"long_line", ok_header + "0,0,0," + std::string(kMaxScriptLineBytes, '0') + "\n", 2,
       static_cast<int>(kMaxScriptLineBytes) + 1, "a line of at most"},
  };
  for (const BadFile& c : cases) {
    const std::string path = writeFile(c.name + ".csv", c.text);
    const std::string message = errorOf(path);
    const std::string where = path + ":" + std::to_string(c.line) + ": ";
    EXPECT_EQ(message.rfind(where, 0), 0u) << c.name << ": " << message;
    EXPECT_NE(message.find("column " + std::to_string(c.column)), std::string::npos)
        << c.name << ": " << message;
    EXPECT_NE(message.find(": expected "), std::string::npos) << c.name << ": " << message;
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.name << ": " << message;
    EXPECT_NE(message.find(", got "), std::string::npos) << c.name << ": " << message;
    EXPECT_LT(message.size(), 400u) << c.name;  // one readable line, even for a binary cell
  }
}

TEST(ScriptInput, FilesWithoutHeaderOrRowsNameTheFile) {
  for (const auto& [name, text, expected] : std::vector<std::array<std::string, 3>>{
           {"empty", "", "expected a header line"},
           {"comments", "# only\n\n  \n", "header line"},
           {"header_only", "t,left_x\n# none\n", "at least one row"}}) {
    const std::string path = writeFile(name + ".csv", text);
    const std::string message = errorOf(path);
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
  const std::string missing = (scratch() / "missing.csv").string();
  EXPECT_NE(errorOf(missing).find(missing), std::string::npos);
  EXPECT_NE(errorOf(scratch().string()).find("input script"), std::string::npos);  // a folder
}

TEST(ScriptInput, RefusesMoreRowsThanTheLimit) {
  std::string text = "t\n";
  text.reserve(kMaxScriptRows * 8);
  for (std::size_t i = 0; i <= kMaxScriptRows; ++i) text += std::to_string(i) + "\n";
  const std::string path = writeFile("many.csv", text);
  const std::string message = errorOf(path);
  EXPECT_EQ(message.rfind(path + ":" + std::to_string(kMaxScriptRows + 2) + ": ", 0), 0u)
      << message;
  EXPECT_NE(message.find("at most 1000000 rows"), std::string::npos) << message;
  // One fewer is fine.
  text.resize(text.size() - std::to_string(kMaxScriptRows).size() - 1);
  EXPECT_EQ(loadInputScript(writeFile("limit.csv", text)).rows().size(), kMaxScriptRows);
}

TEST(ScriptInput, ConstructorChecksRowsAndHold) {
  std::vector<ScriptRow> rows(2);
  rows[0].t_s = 1.0;
  rows[1].t_s = 1.0;
  EXPECT_THROW(ScriptInput("x", rows), Error);
  rows[1].t_s = 2.0;
  EXPECT_NO_THROW(ScriptInput("x", rows));
  EXPECT_THROW(ScriptInput("x", rows, -1.0), Error);
  EXPECT_THROW(ScriptInput("x", rows, std::numeric_limits<double>::infinity()), Error);
  rows[0].t_s = -1.0;
  EXPECT_THROW(ScriptInput("x", rows), Error);
  EXPECT_THROW(ScriptInput("x", {}), Error);
}

// The shipped example does what datasets/teleop/README.md says: deadman held, the stick up
// then right, released, and the script ends.
TEST(ScriptInput, ShippedNudgeExample) {
  ScriptInput script = loadInputScript(SAMFOV_SOURCE_DIR "/datasets/teleop/examples/nudge.csv");
  EXPECT_FALSE(script.read(0.2).input.buttons[kDeadman]);
  const OperatorInput up = script.read(1.0).input;
  EXPECT_TRUE(up.buttons[kDeadman]);
  EXPECT_GT(up.axes[kLeftY], 0.0);
  EXPECT_EQ(up.axes[kLeftX], 0.0);
  const OperatorInput right = script.read(2.5).input;
  EXPECT_TRUE(right.buttons[kDeadman]);
  EXPECT_GT(right.axes[kLeftX], 0.0);
  EXPECT_EQ(right.axes[kLeftY], 0.0);
  EXPECT_FALSE(script.read(4.0).input.buttons[kDeadman]);
  EXPECT_FALSE(script.read(script.endTime() + 0.01).connected);
  // Rows every 0.1 s: never an event older than that while the script runs.
  for (double t = 0.0; t <= script.endTime(); t += 0.01) {
    EXPECT_LE(t - script.read(t).last_event_s, 0.1 + 1e-9) << t;
  }
}

}  // namespace
}  // namespace samfov::teleop
