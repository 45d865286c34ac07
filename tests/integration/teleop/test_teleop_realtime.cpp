// Real time: the 1 kHz control loop keeps its period while the camera thread renders, perceives,
// draws and JPEG-encodes the operator's view of both cameras. The bounds are a few times the
// worst period seen on the 2-core CI machine (README "Teleoperation").
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>

#include "teleop_test_util.hpp"

namespace samfov::teleop {
namespace {

class CountingObserver : public TeleopObserver {
 public:
  void onFrame(int camera, std::vector<std::uint8_t> jpeg) override {
    if (jpeg.size() > 1000 && jpeg[0] == 0xFF && jpeg[1] == 0xD8) ++frames[camera == 0 ? 0 : 1];
  }
  void onState(std::string json) override {
    if (!json.empty() && json.front() == '{') ++states;
  }
  std::atomic<int> frames[2] = {0, 0};
  std::atomic<int> states{0};
};

TEST(TeleopRealtime, LoopKeepsItsPeriodWhileTheViewStreams) {
  const mission::MissionSpec mission = test::defaultMission();
  // The operator pushes the tool around with the deadman held for the whole run.
  ScriptInput input("realtime", test::rows({{0.0, {}, {kDeadman}},
                                            {1.0, {{kLeftX, 0.5}}, {kDeadman}},
                                            {3.0, {{kLeftX, -0.5}}, {kDeadman}},
                                            {5.0, {}, {kDeadman}},
                                            {6.0, {}, {}}}));
  CountingObserver observer;
  TeleopRunOptions run;
  run.input = &input;
  run.observer = &observer;
  run.realtime = true;
  run.duration_s = 6.0;
  const TeleopResult r = runTeleop(mission, run);
  const double periods = r.sim_time_s / 1e-3;
  std::printf(
      "real time: %.1f s simulated in %.1f s wall; period worst %.2f ms, mean %.4f ms, "
      "%ld late of %.0f; worst compute %.3f ms; %d + %d frames encoded, %d dropped\n",
      r.sim_time_s, r.wall_time_s, r.worst_control_period_s * 1e3, r.mean_control_period_s * 1e3,
      r.late_periods, periods, r.worst_control_compute_s * 1e3, observer.frames[0].load(),
      observer.frames[1].load(), r.exposures_dropped);
  // Under a sanitizer (tools/check-sanitize.sh) the code runs 2-15x slower: the test then
  // checks the threads (races, the hand-over), not the timing.
  if (std::getenv("SAMFOV_UNDER_SANITIZER") != nullptr) {
    EXPECT_GT(observer.frames[0].load(), 0);
    EXPECT_GT(observer.states.load(), 0);
    return;
  }
  EXPECT_NEAR(r.wall_time_s, r.sim_time_s, 0.5);
  EXPECT_NEAR(r.mean_control_period_s, 1e-3, 2e-5);
  EXPECT_LT(r.worst_control_period_s, 6e-3);
  EXPECT_LT(r.late_periods, periods / 100);
  EXPECT_LT(r.worst_control_compute_s, 1e-3);
  // The view streamed: at least 5 frames per second of each camera.
  EXPECT_GT(observer.frames[0].load(), 30);
  EXPECT_GT(observer.frames[1].load(), 30);
  EXPECT_GT(observer.states.load(), 30);
}

}  // namespace
}  // namespace samfov::teleop
