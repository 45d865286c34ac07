// samfov eval on the shipped recording (datasets/recordings/yaw_reveal): the errors against its
// ground truth, the occlusion flags against the renderer's label images (an independent peer:
// the rasteriser, not the ray tests), every bad-input case with its reason, and the shards of a
// campaign merged against one unsharded run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "common/cli_runner.hpp"
#include "samfov/dataset/dataset_reader.hpp"
#include "samfov/dataset/joint_interpolation.hpp"
#include "samfov/eval/sequence_evaluator.hpp"
#include "samfov/fov/fov_config.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;

const std::string kRecording = std::string(SAMFOV_SOURCE_DIR) + "/datasets/recordings/yaw_reveal";

std::vector<CameraModel> calibCameras() {
  std::vector<CameraModel> cams;
  for (const char* name : {"cam0", "cam1"}) {
    CameraModel c =
        loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/" + name + ".yaml");
    c.name = name;
    cams.push_back(c);
  }
  return cams;
}

struct Evaluated {
  RobotModel model = loadUrdf(defaultUrdfPath());
  Scene scene = loadScene(defaultScenePath());
  dataset::Dataset data = dataset::loadDataset(kRecording);
  eval::SequenceResult result;
  Evaluated() {
    eval::SequenceEvaluator evaluator(model, scene, fov::loadFovConfig(fov::defaultFovConfigPath()),
                                      calibCameras());
    result = evaluator.evaluate(data);
  }
};

const Evaluated& evaluated() {
  static const Evaluated e;
  return e;
}

TEST(Eval, ErrorsAgainstTheRecordingsGroundTruth) {
  const Evaluated& e = evaluated();
  const eval::SequenceResult& r = e.result;
  EXPECT_EQ(r.frames_skipped, 0);
  ASSERT_EQ(static_cast<int>(r.rows.size()), r.frames_total);
  ASSERT_EQ(r.rows.size(), 20u);
  double box_worst = 0.0, hole_worst = 0.0, hole_meas_worst = 0.0;
  int hole_found = 0, better = 0, fov_frames = 0;
  for (const eval::FrameRow& row : r.rows) {
    ASSERT_TRUE(row.box_tracked) << row.timestamp_ns;
    box_worst = std::max(box_worst, row.box_error_m);
    if (row.hole_tracked) hole_worst = std::max(hole_worst, row.hole_error_m);
    if (row.hole_measured) {
      ++hole_found;
      hole_meas_worst = std::max(hole_meas_worst, row.hole_measured_error_m);
    }
    EXPECT_EQ(row.targets_from, "groundtruth");
    if (row.camera == "cam0") {
      ASSERT_TRUE(std::isfinite(row.fov_score));
      ++fov_frames;
      better += row.better_yaw;
      EXPECT_GE(row.fov_best_score, row.fov_score);
    }
  }
  // The recording turns the base from 0 to -80 deg towards the optimizer's -110 deg: early
  // frames have a better yaw, and the hole, hidden at first, is found later.
  EXPECT_GE(better, 5);
  EXPECT_GE(hole_found, 10);
  std::printf(
      "[eval] %d frames: box error worst %.2f mm, hole estimate worst %.2f mm, single-frame "
      "hole worst %.2f mm (%d found); a better yaw in %d of %d cam0 frames\n",
      static_cast<int>(r.rows.size()), 1e3 * box_worst, 1e3 * hole_worst, 1e3 * hole_meas_worst,
      hole_found, better, fov_frames);
  // Measured 1.5 mm (box) and 2.1 mm (hole).
  EXPECT_LT(box_worst, 0.004);
  EXPECT_LT(hole_worst, 0.006);
}

// The oracle's ray tests against the capsules at the recorded joint state, and the renderer's
// labels at the true camera pose (groundtruth/'s cam0_x.. columns) with the robot drawn where
// it was (its tilt from the true camera pose and the recorded joints): does the robot cover
// each target feature in both?
TEST(Eval, OcclusionFlagsAgreeWithTheRenderedLabels) {
  const Evaluated& e = evaluated();
  SceneRenderer renderer(e.model, e.scene);
  const std::vector<CameraModel> cams = calibCameras();
  RobotData data;
  RenderOptions ro;
  ro.supersample = 1;
  ro.want_rgb = false;
  ro.want_depth = false;
  int compared = 0, agree = 0, hidden_by_robot = 0;
  for (const eval::FrameRow& row : e.result.rows) {
    const CameraModel& cam = row.camera == "cam0" ? cams[0] : cams[1];
    const auto gt = std::find_if(e.data.groundtruth.begin(), e.data.groundtruth.end(),
                                 [&](const auto& s) { return s.timestamp_ns == row.timestamp_ns; });
    ASSERT_NE(gt, e.data.groundtruth.end());
    ASSERT_TRUE(gt->T_W_C.count(row.camera));
    const Eigen::Isometry3d T_W_C = gt->T_W_C.at(row.camera);
    dataset::JointSample js;
    ASSERT_EQ(dataset::interpolateJoints(e.data.joints, row.timestamp_ns, &js),
              dataset::JointLookup::kOk);
    ro.T_W_robot = T_W_C * cameraPoseInWorld(e.model, data, js.q, cam).inverse();
    const RenderResult image = renderer.render(cam, T_W_C, js.q, ro);
    for (const eval::FeatureRow& f : row.features) {
      if (!f.in_frame) continue;
      const int u = static_cast<int>(std::floor(f.pixel.x() + 0.5));
      const int v = static_cast<int>(std::floor(f.pixel.y() + 0.5));
      if (u < 0 || v < 0 || u >= image.width || v >= image.height) continue;
      const std::uint16_t label = image.labelAt(u, v);
      const bool label_robot = label == kLabelArm || label == kLabelPeg;
      const bool oracle_robot = f.occluded && f.occluded_by != "box" && f.occluded_by != "platform";
      ++compared;
      agree += label_robot == oracle_robot;
      hidden_by_robot += oracle_robot;
    }
  }
  const double rate = static_cast<double>(agree) / std::max(1, compared);
  std::printf(
      "[eval] occlusion by the robot: oracle and rendered labels agree on %d of %d "
      "features in frame (%.1f %%; %d hidden by the robot)\n",
      agree, compared, 100.0 * rate, hidden_by_robot);
  EXPECT_GT(compared, 400);
  EXPECT_GT(hidden_by_robot, 50);  // the recording has an occlusion event
  EXPECT_GE(rate, 0.95);
}

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("samfov_eval_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  /// A copy of the shipped recording.
  fs::path copy(const std::string& name) {
    const fs::path to = dir_ / name;
    fs::copy(kRecording, to, fs::copy_options::recursive);
    return to;
  }
  static std::vector<std::string> lines(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::string> out;
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  }
  static void writeLines(const fs::path& p, const std::vector<std::string>& ls) {
    std::ofstream out(p);
    for (const std::string& l : ls) out << l << "\n";
  }
  static std::string imageOf(const fs::path& cam, std::size_t row) {
    const std::string l = lines(cam / "data.csv").at(row);
    return (cam / "data" / l.substr(l.find(',') + 1)).string();
  }
  fs::path dir_;
};

TEST_F(EvalCli, EveryBadInputIsSkippedWithItsReasonAndTheBatchGoesOn) {
  const fs::path bad = copy("bad");
  // cam0: a truncated image, a missing one, garbage where an image should be.
  {
    const std::string p = imageOf(bad / "cam0", 2);
    const std::uintmax_t size = fs::file_size(p);
    fs::resize_file(p, size / 2);
  }
  fs::remove(imageOf(bad / "cam0", 3));
  std::ofstream(imageOf(bad / "cam0", 4)) << "this is not an image";
  // cam1: an empty image, a duplicated row, two rows swapped, an unparsable row.
  std::ofstream(imageOf(bad / "cam1", 1), std::ios::trunc);
  std::vector<std::string> cam1 = lines(bad / "cam1" / "data.csv");
  cam1.insert(cam1.begin() + 6, cam1[5]);
  std::swap(cam1[8], cam1[9]);
  cam1.insert(cam1.begin() + 3, "not-a-timestamp,x.png");
  writeLines(bad / "cam1" / "data.csv", cam1);
  // joints: a 0.6 s hole around t = 2.5 s (the frame there has no joint state).
  std::vector<std::string> joints = lines(bad / "joints" / "data.csv"), kept;
  for (const std::string& l : joints) {
    if (l[0] == '#') {
      kept.push_back(l);
      continue;
    }
    const double t = 1e-9 * (std::stod(l.substr(0, l.find(','))) - 1e18);
    if (t < 2.2 || t > 2.8) kept.push_back(l);
  }
  writeLines(bad / "joints" / "data.csv", kept);
  // A second sequence without cam1/ and groundtruth/; a third that does not exist.
  const fs::path partial = copy("partial");
  fs::remove_all(partial / "cam1");
  fs::remove_all(partial / "groundtruth");
  const fs::path out = dir_ / "out";
  const testing::CliOutcome o = testing::runSamfov(
      "eval " + bad.string() + " " + partial.string() + " " + (dir_ / "missing").string() +
          " --out " + out.string() + " --no-plot --quiet --fov-every 0 --jobs 2",
      dir_);
  ASSERT_EQ(o.exit_code, 3) << o.out << o.err;  // completed, with skips
  EXPECT_NE(o.err.find("missing"), std::string::npos) << o.err;
  std::ifstream in(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  const nlohmann::json& reasons = s["skipped_by_reason"];
  for (const char* r : {"truncated_image", "missing_image", "empty_image", "duplicate_timestamp",
                        "unsorted_timestamp", "unparsable_row", "no_joint_state", "missing_folder",
                        "unreadable_dataset"}) {
    EXPECT_TRUE(reasons.contains(r)) << r << "\n" << reasons.dump();
  }
  EXPECT_TRUE(reasons.contains("unreadable_image") || reasons["truncated_image"] >= 2)
      << reasons.dump();
  std::map<std::string, nlohmann::json> seqs;
  for (const auto& q : s["sequences"]) seqs[q["name"].get<std::string>()] = q;
  ASSERT_EQ(seqs.size(), 3u);
  // bad: 20 frames and one unparsable row; cam0 loses 3 images, cam1 an empty one and the
  // duplicate; the frame at 2.5 s of each camera has no joint state.
  const nlohmann::json& b = seqs["bad"];
  EXPECT_EQ(b["frames_evaluated"].get<int>() + b["frames_skipped"].get<int>(),
            b["frames_total"].get<int>());
  EXPECT_EQ(b["frames_evaluated"].get<int>(), 20 - 3 - 1 - 2);
  EXPECT_EQ(seqs["partial"]["frames_evaluated"].get<int>(), 10);
  EXPECT_FALSE(seqs["partial"]["has_groundtruth"].get<bool>());
  EXPECT_TRUE(seqs["partial"]["cameras"]["cam0"]["box_error_m"]["median"].is_null());
  EXPECT_EQ(seqs["missing"]["frames_evaluated"].get<int>(), 0);
  // Every skipped item names its file and a reason; the report lists them.
  for (const auto& k : s["skipped"]) {
    EXPECT_FALSE(k["file"].get<std::string>().empty()) << k.dump();
    EXPECT_FALSE(k["detail"].get<std::string>().empty()) << k.dump();
  }
  const std::string report = testing::slurp(out / "report.md");
  EXPECT_NE(report.find("no_joint_state"), std::string::npos);
}

/// The file without its measured timings: summary.json's "timing" sections, report.md's
/// "## Timing" section, frames.csv's [ms] columns.
std::string withoutTimings(const fs::path& p) {
  const std::string text = testing::slurp(p);
  if (p.extension() == ".json") {
    nlohmann::json j = nlohmann::json::parse(text);
    j.erase("timing");
    return j.dump(1);
  }
  if (p.extension() == ".md") return text.substr(0, text.find("## Timing"));
  if (p.filename() != "frames.csv") return text;
  std::stringstream in(text), out;
  for (std::string l; std::getline(in, l);) {
    std::size_t cut = l.size();
    for (int i = 0; i < 7; ++i) cut = l.rfind(',', cut - 1);
    out << l.substr(0, cut) << "\n";
  }
  return out.str();
}

TEST_F(EvalCli, ShardsMergedEqualOneUnshardedRun) {
  const fs::path a = copy("a"), b = copy("b"), c = copy("c");
  for (const char* cam : {"cam0", "cam1"}) {  // b: the first 7 frames; c: the first 5
    std::vector<std::string> l = lines(b / cam / "data.csv");
    l.resize(8);
    writeLines(b / cam / "data.csv", l);
    l.resize(6);
    writeLines(c / cam / "data.csv", l);
  }
  const std::string sequences = a.string() + " " + c.string() + " " + b.string();
  const std::string common = " --no-plot --quiet --fov-every 3";
  ASSERT_EQ(testing::runSamfov(
                "eval " + sequences + " --jobs 2 --out " + (dir_ / "u").string() + common, dir_)
                .exit_code,
            0);
  for (const char* shard : {"1/2", "2/2"}) {
    const std::string out = (dir_ / (std::string("s") + shard[0])).string();
    ASSERT_EQ(testing::runSamfov(
                  "eval " + sequences + " --shard " + shard + " --out " + out + common, dir_)
                  .exit_code,
              0);
  }
  // Shard 1 holds a and c (positions 1 and 3 of a, b, c), shard 2 holds b.
  EXPECT_TRUE(fs::exists(dir_ / "s1" / "sequences" / "a"));
  EXPECT_TRUE(fs::exists(dir_ / "s1" / "sequences" / "c"));
  EXPECT_TRUE(fs::exists(dir_ / "s2" / "sequences" / "b"));
  // A shard with nothing to do (4 of 4, of three sequences) still writes an output that merges.
  const testing::CliOutcome empty = testing::runSamfov(
      "eval " + sequences + " --shard 4/4 --out " + (dir_ / "s4").string() + common, dir_);
  ASSERT_EQ(empty.exit_code, 0) << empty.out << empty.err;
  const testing::CliOutcome m = testing::runSamfov(
      "eval merge " + (dir_ / "s1").string() + " " + (dir_ / "s2").string() + " " +
          (dir_ / "s4").string() + " --out " + (dir_ / "m").string() + " --no-plot",
      dir_);
  ASSERT_EQ(m.exit_code, 0) << m.out << m.err;
  for (const char* f :
       {"summary.json", "report.md", "sequences/a/frames.csv", "sequences/b/frames.csv",
        "sequences/c/frames.csv", "sequences/a/features.csv", "sequences/c/tags.csv"}) {
    const std::string u = withoutTimings(dir_ / "u" / f), merged = withoutTimings(dir_ / "m" / f);
    EXPECT_FALSE(u.empty()) << f;
    EXPECT_EQ(u, merged) << f;
  }
  // A merge that would hold a sequence twice is refused.
  const testing::CliOutcome twice =
      testing::runSamfov("eval merge " + (dir_ / "s1").string() + " " + (dir_ / "u").string() +
                             " --out " + (dir_ / "m2").string() + " --no-plot",
                         dir_);
  EXPECT_EQ(twice.exit_code, 1);
  EXPECT_NE(twice.err.find("two of the merged outputs"), std::string::npos) << twice.err;
}

/// Columns of a CSV file (header '#' stripped) as strings, by name.
std::vector<std::map<std::string, std::string>> readCsv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line[0] == '#') line.erase(0, 1);
  const auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (!l.empty() && l.back() == ',') cells.emplace_back();
    return cells;
  };
  const std::vector<std::string> header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

// A recording of the default mission (its first 11 s: search, the yaw turn, approach and align
// with cam1) evaluated offline: the tracker's errors agree with the ones the mission logged.
TEST_F(EvalCli, AgreesWithTheMissionsOwnTrackerOnItsRecording) {
  const std::string mission = (dir_ / "mission.yaml").string();
  std::ofstream(mission) << "scene: " << SAMFOV_SOURCE_DIR << "/models/scene.yaml\n"
                         << "mode: torque\ncontroller: hierarchical\n"
                         << "initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]\n"
                         << "fov: {enabled: true, rate_hz: 10}\ntimeout_s: 11\nseed: 1\n"
                         << "log_decimation: 10\nvideo: false\n";
  const fs::path run = dir_ / "run", rec = dir_ / "rec", out = dir_ / "eval";
  const testing::CliOutcome r =
      testing::runSamfov("run " + mission + " --out " + run.string() + " --record " + rec.string() +
                             " --no-plot --quiet",
                         dir_);
  ASSERT_EQ(r.exit_code, 3) << r.out << r.err;  // the 11 s timeout, by design
  const testing::CliOutcome e = testing::runSamfov(
      "eval " + rec.string() + " --out " + out.string() + " --no-plot --quiet --jobs 2", dir_);
  ASSERT_EQ(e.exit_code, 0) << e.out << e.err;
  const auto log = readCsv(run / "log.csv");
  const auto frames = readCsv(out / "sequences" / "rec" / "frames.csv");
  std::vector<double> t_log;
  for (const auto& row : log) t_log.push_back(std::stod(row.at("t [s]")));
  std::vector<double> d_box, d_hole;
  for (const auto& f : frames) {
    // The mission logs the estimate once the frame has arrived (30 ms latency).
    const double t =
        1e-9 * static_cast<double>(std::stoll(f.at("timestamp [ns]")) - 1000000000000000000LL) +
        0.030;
    const auto it = std::lower_bound(t_log.begin(), t_log.end(), t - 1e-9);
    if (it == t_log.end()) continue;
    const auto& row = log[static_cast<std::size_t>(it - t_log.begin())];
    for (const auto& [eval_col, log_col, out] :
         {std::tuple{"box_error [m]", "box_error [m]", &d_box},
          std::tuple{"hole_error [m]", "hole_error [m]", &d_hole}}) {
      const std::string& a = f.at(eval_col);
      const std::string& b = row.at(log_col);
      if (!a.empty() && b != "nan" && !b.empty())
        out->push_back(std::abs(std::stod(a) - std::stod(b)));
    }
  }
  ASSERT_GT(d_box.size(), 500u);
  ASSERT_GT(d_hole.size(), 200u);
  std::sort(d_box.begin(), d_box.end());
  std::sort(d_hole.begin(), d_hole.end());
  const double hole_p95 = d_hole[static_cast<std::size_t>(0.95 * (d_hole.size() - 1))];
  std::printf(
      "[eval] against the mission's own tracker errors: box |diff| max %.4f mm over %zu "
      "frames; hole |diff| median %.3f mm, p95 %.3f mm, max %.3f mm over %zu\n",
      1e3 * d_box.back(), d_box.size(), 1e3 * d_hole[d_hole.size() / 2], 1e3 * hole_p95,
      1e3 * d_hole.back(), d_hole.size());
  // Measured on the whole mission: box 0.000 mm; hole median 0.03, p95 0.26, max 0.96 mm (eval
  // fuses cam1 from the start, the mission from approach on).
  EXPECT_LT(d_box.back(), 1e-5);
  EXPECT_LT(hole_p95, 0.001);
}

}  // namespace
}  // namespace samfov
