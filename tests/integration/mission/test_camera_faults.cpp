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

/// The default mission from the scenarios' start configuration with `camera_faults` (YAML lines),
/// run without video; prints the tracker's answers, the notes and the events.
MissionResult runWithCameraFaults(const std::string& extra_keys, const std::string& faults) {
  const MissionSpec spec =
      parseMission(yaml::loadString("scene: " + std::string(SAMFOV_SOURCE_DIR) +
                                        "/models/scene.yaml\n"
                                        "mode: torque\n"
                                        "initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]\n"
                                        "video: false\n" +
                                        extra_keys + "camera_faults:\n" + faults,
                                    "camera_faults.yaml"));
  MissionRunOptions options;
  options.video = false;
  const MissionResult r = runMission(spec, options);
  for (const auto& [name, count] : r.frame_results) std::printf("  %s %d\n", name.c_str(), count);
  for (const std::string& note : r.notes) std::printf("  note: %s\n", note.c_str());
  for (const MissionEvent& e : r.events) {
    std::printf("  %7.2f %s -> %s: %s\n", e.t, toString(e.from), toString(e.to), e.reason.c_str());
  }
  return r;
}

TEST(CameraFaults, TheTrackerGatesThemAndTheMissionGoesOn) {
  const MissionResult r =
      runWithCameraFaults("timeout_s: 12\n",
                          "  - {type: wrong_timestamp, camera: cam0, at_s: 5.0, value_s: 0.5}\n"
                          "  - {type: drop, camera: both, at_s: 6.0, duration_s: 1.0}\n"
                          "  - {type: late, camera: cam0, at_s: 8.0, value_s: 0.2}\n"
                          "  - {type: corrupt, camera: both, at_s: 10.0, duration_s: 0.1}\n");
  std::printf(
      "camera faults: %d fault frames of %d; tracker error at insert box %.2f hole %.2f mm;"
      " %.1f s sim in %.1f s wall\n",
      r.camera_fault_frames, r.camera_frames, r.box_error_at_insert_m * 1e3,
      r.hole_error_at_insert_m * 1e3, r.sim_time_s, r.wall_time_s);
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

// cam0 knocked on its mount at 5 s by 2 cm and 2 deg (issue 14): cam0's view of the box and the
// hole moves by about 7 cm and stays there, self-consistent. The tracker must find the broken
// calibration from cam1's disagreement once cam1 sees the hole, name cam0, stop fusing it, and
// the mission must insert on cam1's estimate (datasets/missions/README.md, Camera faults).
TEST(CameraFaults, AKnockedCameraIsFoundAndTheMissionInsertsOnTheOther) {
  const MissionResult r = runWithCameraFaults("",
                                              "  - {type: extrinsic_jump, camera: cam0, at_s: 5.0, "
                                              "translation_m: 0.02, rotation_deg: 2}\n");
  std::printf(
      "extrinsic jump: success %d, inserted %.1f mm, insertion axis %.2f mm from the true hole's,"
      " peak force %.1f N, %.1f s sim in %.1f s wall\n",
      r.success, r.inserted_depth_m * 1e3, r.insertion_lateral_error_m * 1e3,
      r.peak_contact_force_N, r.sim_time_s, r.wall_time_s);
  bool cam0_named = false;
  for (const std::string& note : r.notes)
    cam0_named = cam0_named || note.rfind("cam0's calibration looks broken", 0) == 0;
  EXPECT_TRUE(cam0_named);
  const auto count = [&](const char* key) {
    const auto it = r.frame_results.find(key);
    return it == r.frame_results.end() ? 0 : it->second;
  };
  EXPECT_GT(count("box_rejected_calibration"), 100);
  EXPECT_TRUE(r.success) << r.failure_reason;
  EXPECT_GT(r.inserted_depth_m, 0.05);
  // The hole the insertion aimed at (cam1's: cam0 no longer fused, and cam1 loses the hole under
  // the peg, so the tracker has no hole at insert time).
  EXPECT_LT(r.insertion_lateral_error_m, 0.003);  // measured 1.22 mm
}

}  // namespace
}  // namespace samfov::mission
