// The soak (issue 14): the peg-in-hole mission again and again in one process, each run with a
// new seed (a new start yaw, so the yaw is re-planned each time) and faults drawn at random
// (sensor: NaN readings, spikes, dropped commands; cameras: bursts, late frames, corrupt images,
// wrong timestamps). One CSV row per mission, written as it ends; the resident size after each.
// It ends at the requested simulated time. tools/soak.sh runs it.
//
//   samfov_soak MISSION.yaml --sim-hours H [--seed S] [--out soak.csv]
#include <glog/logging.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <random>
#include <string>

#include "samfov/core/error.hpp"
#include "samfov/mission/mission_runner.hpp"

namespace {

using namespace samfov;
using namespace samfov::mission;

long residentKb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  }
  return -1;
}

/// A few faults at random times of the first 20 s (approach and align happen there).
void addRandomFaults(MissionSpec& spec, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> when(2.0, 20.0);
  std::uniform_int_distribution<int> joint(1, 7);
  Fault nan;
  nan.kind = FaultKind::kNanReading;
  nan.at_s = when(rng);
  nan.joint = joint(rng);
  Fault spike;
  spike.kind = FaultKind::kSpike;
  spike.at_s = when(rng);
  spike.joint = joint(rng);
  spike.value = 0.1;
  Fault dropped;
  dropped.kind = FaultKind::kDroppedPeriod;
  dropped.at_s = when(rng);
  dropped.duration_s = 0.003;
  spec.robot.faults = {nan, spike, dropped};
  CameraFault burst;
  burst.kind = CameraFaultKind::kDrop;
  burst.at_s = when(rng);
  burst.duration_s = 1.0;
  CameraFault late;
  late.kind = CameraFaultKind::kLate;
  late.camera = 0;
  late.at_s = when(rng);
  late.value = 0.15;
  CameraFault corrupt;
  corrupt.kind = CameraFaultKind::kCorrupt;
  corrupt.at_s = when(rng);
  corrupt.duration_s = 0.1;
  CameraFault stamp;
  stamp.kind = CameraFaultKind::kWrongTimestamp;
  stamp.camera = 1;
  stamp.at_s = when(rng);
  stamp.value = 0.5;
  spec.camera_faults = {burst, late, corrupt, stamp};
}

int run(int argc, char** argv) {
  std::string mission_path, out = "soak.csv";
  double sim_hours = 1.0;
  unsigned long seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--sim-hours" && i + 1 < argc) {
      sim_hours = std::strtod(argv[++i], nullptr);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoul(argv[++i], nullptr, 10);
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (mission_path.empty() && a.rfind("--", 0) != 0) {
      mission_path = a;
    } else {
      throw Error(a,
                  "unknown argument (samfov_soak MISSION.yaml --sim-hours H [--seed S] "
                  "[--out soak.csv])");
    }
  }
  if (mission_path.empty()) throw Error("samfov_soak", "expected a MISSION.yaml");
  if (!(sim_hours > 0.0 && sim_hours <= 100.0)) throw Error("--sim-hours", "expected (0, 100]");
  const MissionSpec base = loadMission(mission_path);
  std::ofstream csv(out);
  if (!csv) throw Error(out, "cannot open for writing");
  csv << "run,seed,start_yaw_deg,success,failure_reason,inserted_depth_mm,box_error_mm,"
         "hole_error_mm,false_holes,camera_fault_frames,sim_s,wall_s,rss_kb\n";
  const long rss_start = residentKb();
  std::printf("soak: %s, %.2f simulated hours, seed %lu, resident %ld kB at the start\n",
              mission_path.c_str(), sim_hours, seed, rss_start);
  double sim_total = 0.0, wall_total = 0.0;
  int runs = 0, successes = 0;
  long rss_max = rss_start;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> start_yaw(-30.0, 30.0);
  while (sim_total < sim_hours * 3600.0) {
    MissionSpec spec = base;
    applySeed(spec, seed + static_cast<unsigned long>(runs));
    spec.robot.initial_q[0] = start_yaw(rng) * M_PI / 180.0;
    addRandomFaults(spec, rng);
    MissionRunOptions options;
    options.video = false;
    const MissionResult r = runMission(spec, options);
    const long rss = residentKb();
    rss_max = std::max(rss_max, rss);
    ++runs;
    successes += r.success ? 1 : 0;
    sim_total += r.sim_time_s;
    wall_total += r.wall_time_s;
    std::string reason = r.failure_reason;
    for (char& c : reason) {
      if (c == ',' || c == '\n') c = ';';
    }
    char row[512];
    std::snprintf(row, sizeof(row), "%d,%lu,%.2f,%d,%s,%.2f,%.3f,%.3f,%d,%d,%.2f,%.1f,%ld\n", runs,
                  seed + static_cast<unsigned long>(runs - 1), spec.robot.initial_q[0] * 180 / M_PI,
                  r.success ? 1 : 0, reason.c_str(), r.inserted_depth_m * 1e3,
                  r.box_error_at_insert_m * 1e3, r.hole_error_at_insert_m * 1e3,
                  r.false_hole_frames, r.camera_fault_frames, r.sim_time_s, r.wall_time_s, rss);
    csv << row << std::flush;
    std::printf("soak: run %d %s (%.1f s sim, %.0f s wall), resident %ld kB; %.2f of %.2f h\n",
                runs, r.success ? "ok" : ("FAILED: " + r.failure_reason).c_str(), r.sim_time_s,
                r.wall_time_s, rss, sim_total / 3600.0, sim_hours);
    std::fflush(stdout);
  }
  const long rss_end = residentKb();
  std::printf(
      "soak: %d missions, %d succeeded, %.2f simulated hours in %.2f wall hours; resident "
      "%ld kB at the start, %ld at the end, %ld at most; rows in %s\n",
      runs, successes, sim_total / 3600.0, wall_total / 3600.0, rss_start, rss_end, rss_max,
      out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // As in samfov's CLI: Ceres's solver terminations go to glog's ERROR stream; samfov checks
  // every summary itself.
  FLAGS_minloglevel = google::GLOG_FATAL;
  try {
    return run(argc, argv);
  } catch (const samfov::Error& e) {
    std::fprintf(stderr, "samfov_soak: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "samfov_soak: internal error: %s\n", e.what());
    return 2;
  }
}
