// The autonomous peg-in-hole mission end to end (simulator with contact, rendered cameras,
// perception, FoV optimizer, hierarchical controller): the default mission, which starts with
// the hole hidden from cam0 by the arm, succeeds; with the FoV optimizer off it must fail to see
// the hole; the tight-clearance variant succeeds. Each run takes one to three minutes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "samfov/mission/mission_runner.hpp"

namespace samfov::mission {
namespace {

std::string missionPath(const std::string& name) {
  return std::string(SAMFOV_SOURCE_DIR) + "/datasets/missions/" + name;
}

std::string outDir(const std::string& name) {
  const std::string dir = std::string(SAMFOV_BINARY_DIR) + "/test_missions/" + name;
  std::filesystem::remove_all(dir);
  return dir;
}

void print(const MissionResult& r) {
  std::printf("success %d (%s), depth max %.1f mm of %.1f, peak force %.1f N, retries %d, "
              "false holes %d/%d, cam0 hole frames %d, errors at insert box %.1f hole %.1f mm, "
              "%.1f s sim in %.1f s wall (render %.1f, perception %.1f, fov %.1f, physics %.1f)\n",
              r.success, r.failure_reason.c_str(), r.max_depth_m * 1e3, r.hole_depth_m * 1e3,
              r.peak_contact_force_N, r.retries, r.false_hole_frames, r.camera_frames,
              r.hole_seen_cam0_frames, r.box_error_at_insert_m * 1e3,
              r.hole_error_at_insert_m * 1e3, r.sim_time_s, r.wall_time_s, r.stages.rendering,
              r.stages.perception, r.stages.fov, r.stages.physics);
  for (const MissionEvent& e : r.events) {
    std::printf("  %7.2f %s -> %s: %s\n", e.t, toString(e.from), toString(e.to), e.reason.c_str());
  }
}

TEST(PegInHoleMission, DefaultMissionSucceeds) {
  const MissionSpec spec = loadMission(missionPath("peg_in_hole.yaml"));
  MissionRunOptions options;
  options.out_dir = outDir("default");
  const MissionResult r = runMission(spec, options);
  print(r);
  EXPECT_TRUE(r.success) << r.failure_reason;
  EXPECT_GE(r.max_depth_m, 0.9 * r.hole_depth_m);
  EXPECT_EQ(r.false_hole_frames, 0);
  // It needed the view: the hole was hidden from cam0 at the start and the base turned.
  const double fov_adjust_at = [&] {
    for (const MissionEvent& e : r.events) {
      if (e.to == MissionState::kApproach) return e.t;
    }
    return -1.0;
  }();
  EXPECT_GT(fov_adjust_at, 1.0);
  EXPECT_GT(std::abs(r.final_yaw_rad - spec.robot.initial_q[0]), 20.0 * M_PI / 180.0);
  EXPECT_LT(r.hole_error_at_insert_m, 0.004);
  // Measured 95-160 s (busy machine); the issue asks for 3 minutes on an idle one. A loose guard
  // here, as ctest runs other tests beside it.
  EXPECT_LT(r.wall_time_s, 400.0);
  for (const char* file : {"log.csv", "events.jsonl", "summary.json", "run.mp4", "mission.yaml"}) {
    EXPECT_TRUE(std::filesystem::exists(options.out_dir + "/" + file)) << file;
  }
  EXPECT_GT(std::filesystem::file_size(options.out_dir + "/run.mp4"), 10000u);
}

TEST(PegInHoleMission, WithoutTheFovOptimizerTheHoleIsNeverSeen) {
  MissionSpec spec = loadMission(missionPath("peg_in_hole.yaml"));
  spec.fov.enabled = false;
  spec.video = false;
  MissionRunOptions options;
  options.out_dir = outDir("no_fov");
  const MissionResult r = runMission(spec, options);
  print(r);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.failure_reason.find("not seen"), std::string::npos) << r.failure_reason;
  EXPECT_EQ(r.hole_seen_cam0_frames, 0);
  EXPECT_LT(r.max_depth_m, 0.0);  // the peg never entered
  EXPECT_EQ(r.false_hole_frames, 0);
  // A failed mission still writes its folder.
  EXPECT_TRUE(std::filesystem::exists(options.out_dir + "/summary.json"));
  EXPECT_TRUE(std::filesystem::exists(options.out_dir + "/log.csv"));
}

TEST(PegInHoleMission, TightClearanceSucceeds) {
  MissionSpec spec = loadMission(missionPath("peg_in_hole_tight.yaml"));
  spec.video = false;
  MissionRunOptions options;
  options.out_dir = outDir("tight");
  const MissionResult r = runMission(spec, options);
  print(r);
  EXPECT_TRUE(r.success) << r.failure_reason;
  EXPECT_GE(r.max_depth_m, 0.9 * r.hole_depth_m);
  EXPECT_EQ(r.false_hole_frames, 0);
}

}  // namespace
}  // namespace samfov::mission
