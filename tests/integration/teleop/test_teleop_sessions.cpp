// Teleop sessions with scripted operators on the default mission, in fast mode (deterministic):
// the shipped shared-control insertion with the FoV optimizer on and with the yaw held; each
// way the tool comes to rest (deadman released, input stale, input lost); the operator's yaw;
// the autonomy hand-over. Distances are measured from log.csv (the truth), not from the
// loop's own stop records alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "samfov/operator_input/script_input.hpp"
#include "teleop_test_util.hpp"

namespace samfov::teleop {
namespace {

using test::Segment;

std::string outDir(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("samfov_teleop_" + name)).string();
}

std::string freshOutDir(const std::string& name) {
  std::filesystem::remove_all(outDir(name));
  return outDir(name);
}

TeleopResult runScript(const std::string& name, std::vector<ScriptRow> rows,
                       TeleopConfig config = {}, bool fov = true, double duration = 0.0) {
  mission::MissionSpec mission = test::defaultMission();
  mission.fov.enabled = fov;
  ScriptInput input(name, std::move(rows));
  TeleopRunOptions run;
  run.out_dir = freshOutDir(name);
  run.config = config;
  run.input = &input;
  run.realtime = false;
  run.end_when_input_lost = true;
  run.duration_s = duration;
  return runTeleop(mission, run);
}

double fraction(int n, int d) { return d > 0 ? static_cast<double>(n) / d : 1.0; }

TeleopResult sharedInsertion(bool fov) {
  mission::MissionSpec mission = test::defaultMission();
  mission.fov.enabled = fov;
  ScriptInput input = loadInputScript(SAMFOV_SOURCE_DIR "/datasets/teleop/shared_insertion.csv");
  TeleopRunOptions run;
  run.out_dir = freshOutDir(fov ? "shared_fov" : "shared_held");
  run.config.twist_frame = JoystickFrame::kWorld;
  run.input = &input;
  run.realtime = false;
  run.end_when_input_lost = true;
  const TeleopResult r = runTeleop(mission, run);
  std::printf(
      "FoV %s: cam0 %d frames, %d without the hole (%d of %d with the peg above the "
      "mouth); depth %.1f mm, peak contact %.1f N\n",
      fov ? "on" : "off", r.camera_frames[0], r.cam0_frames_without_hole,
      r.cam0_frames_above_mouth_without_hole, r.cam0_frames_above_mouth, r.max_depth_m * 1e3,
      r.peak_contact_force_N);
  return r;
}

TEST(TeleopSessions, SharedInsertionWithTheFovOptimizer) {
  const TeleopResult r = sharedInsertion(true);
  EXPECT_TRUE(r.inserted);
  EXPECT_GE(r.max_depth_m, 0.95 * r.hole_depth_m);
  EXPECT_LT(r.peak_contact_force_N, 100.0);
  EXPECT_EQ(r.false_hole_frames, 0);
  EXPECT_EQ(r.stick_mirrored_samples, 0);
  // The optimizer turns the base so cam0 sees the hole for most of the approach.
  EXPECT_LT(fraction(r.cam0_frames_above_mouth_without_hole, r.cam0_frames_above_mouth), 0.35);
  EXPECT_GT(r.yaw_target_changes, 0);
}

TEST(TeleopSessions, SharedInsertionWithTheYawHeld) {
  const TeleopResult r = sharedInsertion(false);
  // cam1 on the flange still guides the fixture, but cam0 loses sight of the hole: the arm hides
  // it at the start yaw.
  EXPECT_GT(fraction(r.cam0_frames_above_mouth_without_hole, r.cam0_frames_above_mouth), 0.6);
  EXPECT_EQ(r.yaw_target_changes, 0);
}

/// Full stick in W's +y from 0.5 s (deadman held), then the given ending at 2.5 s.
std::vector<Segment> pushThen(const std::vector<Segment>& ending) {
  std::vector<Segment> s{{0.0, {}, {}}, {0.5, {{kLeftY, 1.0}}, {kDeadman}}};
  s.insert(s.end(), ending.begin(), ending.end());
  return s;
}

struct Rest {
  double reference_travel = 0.0, tip_travel = 0.0;
};

/// From the log: how far the reference and the true tip went after time t0.
Rest travelAfter(const std::string& dir, double t0) {
  const auto log = test::readLog(dir + "/log.csv");
  const auto& t = log.at("t [s]");
  std::size_t i0 = 0;
  while (i0 + 1 < t.size() && t[i0] < t0) ++i0;
  Rest r;
  for (std::size_t i = i0; i < t.size(); ++i) {
    const auto d = [&](const char* x, const char* y, const char* z) {
      return std::hypot(log.at(x)[i] - log.at(x)[i0], log.at(y)[i] - log.at(y)[i0],
                        log.at(z)[i] - log.at(z)[i0]);
    };
    r.reference_travel =
        std::max(r.reference_travel, d("ee_des_x [m]", "ee_des_y [m]", "ee_des_z [m]"));
    r.tip_travel = std::max(r.tip_travel, d("ee_x [m]", "ee_y [m]", "ee_z [m]"));
  }
  return r;
}

TEST(TeleopSessions, DeadmanReleaseStopsWithinTheBrakingDistance) {
  TeleopConfig config;
  config.twist_frame = JoystickFrame::kWorld;
  const TeleopResult r = runScript(
      "stop_deadman", test::rows(pushThen({{2.5, {{kLeftY, 1.0}}, {}}, {4.5, {}, {}}})), config);
  ASSERT_EQ(r.stops.size(), 1u);
  const StopEvent& s = r.stops[0];
  EXPECT_EQ(s.cause, "deadman released");
  EXPECT_NEAR(s.t, 2.5, 0.002);
  // Taken after the release's first period: one period of deceleration below full speed.
  EXPECT_NEAR(s.speed_m_s, config.limits.linear_speed_m_s,
              config.limits.linear_accel_m_s2 * 1e-3 + 1e-9);
  const double braking =
      std::pow(config.limits.linear_speed_m_s, 2) / (2.0 * config.limits.linear_accel_m_s2);
  const Rest rest = travelAfter(outDir("stop_deadman"), 2.5);
  std::printf(
      "deadman: reference %.2f mm, tip %.2f mm (braking distance %.2f mm), rest after %.2f s\n",
      rest.reference_travel * 1e3, rest.tip_travel * 1e3, braking * 1e3, s.rest_after_s);
  EXPECT_LE(rest.reference_travel, braking + 0.001);
  EXPECT_LE(rest.tip_travel, braking + 0.003);
  // The reference rests after v/a = 0.2 s; the true tip settles below 1 mm/s later (measured
  // 1.7 s: the impedance's slow tail while the base keeps turning).
  EXPECT_GT(s.rest_after_s, 0.0);
  EXPECT_LT(s.rest_after_s, 4.0);
}

TEST(TeleopSessions, StaleInputStopsWithinTimeoutTravelPlusBraking) {
  TeleopConfig config;
  config.twist_frame = JoystickFrame::kWorld;
  // The last event at 2.5 s still says "full stick, deadman held"; then nothing until 4.5 s.
  std::vector<ScriptRow> rows = test::rows(pushThen({{2.5, {{kLeftY, 1.0}}, {kDeadman}}}));
  ScriptRow late;
  late.t_s = 4.5;
  rows.push_back(late);
  const TeleopResult r = runScript("stop_stale", rows, config);
  ASSERT_GE(r.stops.size(), 1u);
  EXPECT_EQ(r.stops[0].cause, "input stale");
  EXPECT_NEAR(r.stops[0].t, 2.5 + config.input_timeout_s, 0.002);
  const double v = config.limits.linear_speed_m_s;
  const double bound = v * config.input_timeout_s + v * v / (2.0 * config.limits.linear_accel_m_s2);
  const Rest rest = travelAfter(outDir("stop_stale"), 2.5);
  std::printf("stale: reference %.2f mm, tip %.2f mm from the last event (bound %.2f mm)\n",
              rest.reference_travel * 1e3, rest.tip_travel * 1e3, bound * 1e3);
  EXPECT_LE(rest.reference_travel, bound + 0.001);
  EXPECT_GE(rest.reference_travel, 0.9 * bound);  // it did keep going until the timeout
  EXPECT_LE(rest.tip_travel, bound + 0.003);
}

TEST(TeleopSessions, ScriptEndIsADeviceLostAndStops) {
  TeleopConfig config;
  config.twist_frame = JoystickFrame::kWorld;
  // The script ends mid-motion, deadman held: the device is gone.
  const TeleopResult r =
      runScript("stop_lost", test::rows(pushThen({{2.5, {{kLeftY, 1.0}}, {kDeadman}}})), config);
  ASSERT_GE(r.stops.size(), 1u);
  EXPECT_EQ(r.stops[0].cause, "input lost");
  const double v = config.limits.linear_speed_m_s;
  const double braking = v * v / (2.0 * config.limits.linear_accel_m_s2);
  const Rest rest = travelAfter(outDir("stop_lost"), r.stops[0].t);
  std::printf("lost: reference %.2f mm, tip %.2f mm (braking distance %.2f mm)\n",
              rest.reference_travel * 1e3, rest.tip_travel * 1e3, braking * 1e3);
  EXPECT_LE(rest.reference_travel, braking + 0.001);
  EXPECT_LE(rest.tip_travel, braking + 0.003);
  EXPECT_GT(r.stops[0].rest_after_s, 0.0);
}

TEST(TeleopSessions, OperatorTakesTheYawAndGivesItBack) {
  // take_yaw at 0.5 s, right stick +x for 2 s (yaw rate +0.2 rad/s), give back at 3.5 s.
  const std::vector<Segment> s{{0.0, {}, {}},
                               {0.3, {}, {kDeadman}},
                               {0.5, {}, {kDeadman, kTakeYaw}},
                               {0.6, {}, {kDeadman}},
                               {1.0, {{kRightX, 1.0}}, {kDeadman}},
                               {3.0, {}, {kDeadman}},
                               {3.5, {}, {kDeadman, kTakeYaw}},
                               {3.6, {}, {kDeadman}},
                               {6.0, {}, {}}};
  TeleopConfig config;
  config.fixture.enabled = false;  // only the yaw moves
  const TeleopResult r = runScript("operator_yaw", test::rows(s), config);
  const auto log = test::readLog(outDir("operator_yaw") + "/log.csv");
  const auto& t = log.at("t [s]");
  const auto& yaw = log.at("yaw [rad]");
  const auto& source = log.at("yaw_source [0 fov/1 operator]");
  const auto at = [&](double time) {
    std::size_t i = 0;
    while (i + 1 < t.size() && t[i] < time) ++i;
    return i;
  };
  EXPECT_EQ(source[at(0.4)], 0.0);
  EXPECT_EQ(source[at(2.0)], 1.0);
  EXPECT_EQ(source[at(4.0)], 0.0);
  // The stick for 2 s: 0.4 s ramp up at 0.5 rad/s^2 (0.04 rad), 1.6 s at 0.2 rad/s (0.32 rad),
  // and the ramp down after the stick's release (0.04 rad): 0.40 rad.
  const double turned = yaw[at(3.4)] - yaw[at(0.9)];
  std::printf("operator yaw: turned %.4f rad (expected 0.40)\n", turned);
  EXPECT_NEAR(turned, 0.40, 0.005);
  // The tool held still in W while the base turned under it (the hierarchy's null space).
  const Rest rest = travelAfter(outDir("operator_yaw"), 0.9);
  EXPECT_LT(rest.reference_travel, 1e-9);
  EXPECT_LT(rest.tip_travel, 0.003);
  (void)r;
}

TEST(TeleopSessions, AutonomyButtonHandsTheInsertionOverAndBack) {
  // Deadman held; autonomy pressed at 0.5 s; the autonomous insertion runs to its end.
  const std::vector<Segment> s{{0.0, {}, {}},
                               {0.3, {}, {kDeadman}},
                               {0.5, {}, {kDeadman, kAutonomy}},
                               {0.6, {}, {kDeadman}},
                               {45.0, {}, {}}};
  const TeleopResult r = runScript("autonomy", test::rows(s), TeleopConfig{}, true, 46.0);
  EXPECT_EQ(r.autonomy_runs, 1);
  EXPECT_EQ(r.autonomy_successes, 1);
  EXPECT_GE(r.max_depth_m, 0.9 * r.hole_depth_m);
  std::printf("autonomy: depth %.1f mm, peak contact %.1f N\n", r.max_depth_m * 1e3,
              r.peak_contact_force_N);
}

TEST(TeleopSessions, ReleasingTheDeadmanStopsTheAutonomy) {
  const std::vector<Segment> s{
      {0.0, {}, {}},         {0.3, {}, {kDeadman}}, {0.5, {}, {kDeadman, kAutonomy}},
      {0.6, {}, {kDeadman}}, {3.0, {}, {}},         {5.0, {}, {}}};
  const TeleopResult r = runScript("autonomy_stop", test::rows(s));
  EXPECT_EQ(r.autonomy_runs, 1);
  EXPECT_EQ(r.autonomy_successes, 0);
  // Held after the release: the reference comes to rest.
  const Rest rest = travelAfter(outDir("autonomy_stop"), 3.1);
  EXPECT_LT(rest.reference_travel, 0.01);
}

}  // namespace
}  // namespace samfov::teleop
