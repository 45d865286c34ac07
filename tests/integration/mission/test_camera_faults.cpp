// Camera faults in the mission (issue 14; mission key camera_faults): the default mission's first
// 12 s with a wrong timestamp, a 1 s burst without frames during the approach, a late frame that
// arrives out of order and corrupt images. The reactions (datasets/missions/README.md, Camera
// faults): a frame stamped beyond the joint buffer is refused (no_joint_state), a burst only ages
// the estimates, a late frame is fused at its own exposure time, a corrupt image yields no
// measurement; the mission keeps going and the tracker keeps its accuracy.
#include <gtest/gtest.h>

#include <cstdio>

#include "samfov/mission/mission_runner.hpp"

namespace samfov::mission {
namespace {

TEST(CameraFaults, TheTrackerGatesThemAndTheMissionGoesOn) {
  const MissionSpec spec = parseMission(
      yaml::loadString("scene: " + std::string(SAMFOV_SOURCE_DIR) +
                           "/models/scene.yaml\n"
                           "mode: torque\n"
                           "initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]\n"
                           "timeout_s: 12\n"
                           "video: false\n"
                           "camera_faults:\n"
                           "  - {type: wrong_timestamp, camera: cam0, at_s: 5.0, value_s: 0.5}\n"
                           "  - {type: drop, camera: both, at_s: 6.0, duration_s: 1.0}\n"
                           "  - {type: late, camera: cam0, at_s: 8.0, value_s: 0.2}\n"
                           "  - {type: corrupt, camera: both, at_s: 10.0, duration_s: 0.1}\n",
                       "camera_faults.yaml"));
  MissionRunOptions options;
  options.video = false;
  const MissionResult r = runMission(spec, options);
  std::printf(
      "camera faults: %d fault frames of %d; tracker error at insert box %.2f hole %.2f mm;"
      " %.1f s sim in %.1f s wall\n",
      r.camera_fault_frames, r.camera_frames, r.box_error_at_insert_m * 1e3,
      r.hole_error_at_insert_m * 1e3, r.sim_time_s, r.wall_time_s);
  for (const auto& [name, count] : r.frame_results) std::printf("  %s %d\n", name.c_str(), count);
  for (const MissionEvent& e : r.events) {
    std::printf("  %7.2f %s -> %s: %s\n", e.t, toString(e.from), toString(e.to), e.reason.c_str());
  }
  // The faults acted: 1 timestamp, 2 x 30 dropped, 1 late, 2 x 3 corrupt exposures (boundaries
  // may add one each).
  EXPECT_GE(r.camera_fault_frames, 68);
  EXPECT_LE(r.camera_fault_frames, 74);
  // The frame stamped 0.5 s in the future has no joint state to place the camera: refused.
  const auto count = [&](const char* key) {
    const auto it = r.frame_results.find(key);
    return it == r.frame_results.end() ? 0 : it->second;
  };
  EXPECT_GE(count("box_no_joint_state"), 1);
  EXPECT_EQ(r.false_hole_frames, 0);
  // The mission went on through the faults: it reached align (cam1 above the hole) by 12 s
  // (measured: approach at 7.8 s, align at 8.3 s; 60 s of wall time on a loaded machine).
  bool reached_align = false;
  for (const MissionEvent& e : r.events)
    reached_align = reached_align || e.to == MissionState::kAlign;
  EXPECT_TRUE(reached_align);
  EXPECT_FALSE(r.success);  // 12 s is too short to insert; a timeout, not an abort for a fault
  EXPECT_NE(r.failure_reason.find("timeout"), std::string::npos) << r.failure_reason;
}

}  // namespace
}  // namespace samfov::mission
