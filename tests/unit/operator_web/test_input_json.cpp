// parseInputJson, the parser of POST /api/input: every name, the defaults, and each class of bad
// body the server answers with 400.
#include <gtest/gtest.h>

#include <string>

#include "samfov/operator_web/input_json.hpp"

namespace samfov::teleop {
namespace {

TEST(InputJson, ReadsEveryAxisAndButtonByName) {
  OperatorInput in;
  std::string error;
  ASSERT_TRUE(parseInputJson(R"({"axes": {"left_x": 0.5, "left_y": -1, "right_x": 0.25,
      "right_y": 1.0, "trigger_left": 0, "trigger_right": 0.75},
      "buttons": {"deadman": true, "take_yaw": false, "autonomy": true, "cycle_frame": true}})",
                             &in, &error))
      << error;
  EXPECT_DOUBLE_EQ(in.axes[kLeftX], 0.5);
  EXPECT_DOUBLE_EQ(in.axes[kLeftY], -1.0);
  EXPECT_DOUBLE_EQ(in.axes[kRightX], 0.25);
  EXPECT_DOUBLE_EQ(in.axes[kRightY], 1.0);
  EXPECT_DOUBLE_EQ(in.axes[kTriggerLeft], 0.0);
  EXPECT_DOUBLE_EQ(in.axes[kTriggerRight], 0.75);
  EXPECT_TRUE(in.buttons[kDeadman]);
  EXPECT_FALSE(in.buttons[kTakeYaw]);
  EXPECT_TRUE(in.buttons[kAutonomy]);
  EXPECT_TRUE(in.buttons[kCycleFrame]);
}

TEST(InputJson, MissingNamesAreZeroAndReleased) {
  OperatorInput in;
  in.axes[kLeftX] = 0.3;  // must be overwritten: a body is a whole input, not a patch
  in.buttons[kAutonomy] = true;
  std::string error;
  ASSERT_TRUE(parseInputJson(R"({"buttons": {"deadman": true}})", &in, &error)) << error;
  for (double a : in.axes) EXPECT_EQ(a, 0.0);
  EXPECT_TRUE(in.buttons[kDeadman]);
  EXPECT_FALSE(in.buttons[kAutonomy]);
  ASSERT_TRUE(parseInputJson("{}", &in, &error)) << error;
  EXPECT_FALSE(in.buttons[kDeadman]);
}

TEST(InputJson, RejectsEachBadClassWithOneLineAndKeepsTheInput) {
  const char* bad[] = {
      "",
      "not json",
      "{\"axes\": {\"left_x\": 0.5}",  // truncated
      "[1, 2]",
      "42",
      R"({"axes": [0.5]})",
      R"({"buttons": true})",
      R"({"axes": {"left_z": 0.5}})",
      R"({"buttons": {"fire": true}})",
      R"({"axes": {}, "extra": 1})",
      R"({"axes": {"left_x": 1.5}})",
      R"({"axes": {"left_y": -1.0001}})",
      R"({"axes": {"trigger_left": -0.1}})",
      R"({"axes": {"trigger_right": 1.01}})",
      R"({"axes": {"left_x": 1e400}})",
      R"({"axes": {"left_x": NaN}})",
      R"({"axes": {"left_x": "0.5"}})",
      R"({"axes": {"left_x": true}})",
      R"({"axes": {"left_x": null}})",
      R"({"buttons": {"deadman": 1}})",
      R"({"buttons": {"deadman": "true"}})",
      R"({"buttons": {"deadman": null}})",
  };
  for (const char* body : bad) {
    OperatorInput in;
    in.axes[kLeftX] = 0.125;
    in.buttons[kDeadman] = true;
    std::string error;
    EXPECT_FALSE(parseInputJson(body, &in, &error)) << body;
    EXPECT_FALSE(error.empty()) << body;
    EXPECT_EQ(error.find('\n'), std::string::npos) << body;
    EXPECT_LT(error.size(), 120u) << body;
    EXPECT_EQ(in.axes[kLeftX], 0.125) << body;
    EXPECT_TRUE(in.buttons[kDeadman]) << body;
  }
}

TEST(InputJson, ReasonNamesTheOffenderAndStaysShortForLongKeys) {
  OperatorInput in;
  std::string error;
  EXPECT_FALSE(parseInputJson(R"({"axes": {"left_x": 2}})", &in, &error));
  EXPECT_NE(error.find("left_x"), std::string::npos) << error;
  EXPECT_NE(error.find("[-1, 1]"), std::string::npos) << error;
  const std::string long_key = "{\"" + std::string(5000, 'k') + "\\n\": 1}";
  EXPECT_FALSE(parseInputJson(long_key, &in, &error));
  EXPECT_LT(error.size(), 120u);
  EXPECT_EQ(error.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace samfov::teleop
