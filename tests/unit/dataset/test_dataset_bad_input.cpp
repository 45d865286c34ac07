// Every bad input of a dataset folder, each with its reason: the reader reports and goes on;
// only a missing folder or a missing/headerless cam0/data.csv is an error naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "dataset_test_util.hpp"
#include "samfov/core/error.hpp"
#include "samfov/dataset/dataset_reader.hpp"
#include "samfov/dataset/dataset_writer.hpp"
#include "samfov/dataset/frame_image.hpp"
#include "samfov/perception/camera_io.hpp"

namespace samfov::dataset {
namespace {

namespace fs = std::filesystem;
using test::writeText;

/// A valid two-image cam0 (no sensor.yaml unless asked), nothing else.
std::string minimalDataset(const std::string& name) {
  const std::string dir = test::datasetTempDir(name);
  CameraSensor s;
  s.camera = loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
  s.rate_hz = 30;
  DatasetWriter writer(dir, {s});
  const std::vector<std::uint8_t> img = test::rampImage(16, 8, 1);
  writer.addImage(0, 1000000000000000000LL, img.data(), 16, 8, 16);
  writer.addImage(0, 1000000000033000000LL, img.data(), 16, 8, 16);
  return dir;
}

std::vector<DatasetIssue> issuesOf(const Dataset& ds, IssueReason reason) {
  std::vector<DatasetIssue> out;
  for (const DatasetIssue& i : ds.issues)
    if (i.reason == reason) out.push_back(i);
  return out;
}

std::string errorOf(const std::string& dir) {
  try {
    loadDataset(dir);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(DatasetBadInput, MissingFolderOrCam0CsvIsAnErrorNamingTheFile) {
  EXPECT_NE(errorOf("/nonexistent/samfov_dataset").find("/nonexistent/samfov_dataset"),
            std::string::npos);
  const std::string dir = test::datasetTempDir("no_cam0");
  std::string e = errorOf(dir);
  EXPECT_NE(e.find("cam0/data.csv"), std::string::npos) << e;
  fs::create_directories(dir + "/cam0");
  e = errorOf(dir);
  EXPECT_NE(e.find("cam0/data.csv"), std::string::npos) << e;
  writeText(dir + "/cam0/data.csv", "#time,file\n1,a.png\n");
  e = errorOf(dir);
  EXPECT_NE(e.find("cam0/data.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("timestamp [ns]"), std::string::npos) << e;
  writeText(dir + "/cam0/data.csv", "#timestamp [ns],image\n1,a.png\n");
  e = errorOf(dir);
  EXPECT_NE(e.find("filename"), std::string::npos) << e;
  writeText(dir + "/cam0/data.csv", "");
  e = errorOf(dir);
  EXPECT_NE(e.find("empty file"), std::string::npos) << e;
}

TEST(DatasetBadInput, WriterRefusesAFolderWithOldImages) {
  const std::string dir = minimalDataset("rewrite");
  CameraSensor s;
  s.camera.name = "cam0";
  try {
    DatasetWriter again(dir, {s});
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cam0/data"), std::string::npos) << e.what();
  }
}

TEST(DatasetBadInput, MissingCam1JointsAndGroundTruthAreReportedNotThrown) {
  const Dataset ds = loadDataset(minimalDataset("optional"));
  ASSERT_EQ(ds.cameras.size(), 1u);
  EXPECT_EQ(ds.cameras[0].frames.size(), 2u);
  const auto missing = issuesOf(ds, IssueReason::kMissingFolder);
  ASSERT_EQ(missing.size(), 3u);
  EXPECT_NE(missing[0].file.find("cam1"), std::string::npos);
  EXPECT_NE(missing[1].file.find("joints"), std::string::npos);
  EXPECT_NE(missing[2].file.find("groundtruth"), std::string::npos);
  EXPECT_FALSE(ds.has_groundtruth);
  EXPECT_TRUE(ds.joints.empty());
  EXPECT_EQ(ds.skippedCount(), 3);
  EXPECT_STREQ(toString(missing[0].reason), "missing_folder");
}

TEST(DatasetBadInput, RowPointingAtAMissingFileIsSkipped) {
  const std::string dir = minimalDataset("missing_image");
  std::ofstream(dir + "/cam0/data.csv", std::ios::app) << "1000000000066000000,gone.png\n";
  const Dataset ds = loadDataset(dir);
  EXPECT_EQ(ds.cameras[0].frames.size(), 2u);
  const auto issues = issuesOf(ds, IssueReason::kMissingImage);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_NE(issues[0].file.find("gone.png"), std::string::npos);
  EXPECT_NE(issues[0].detail.find("line 4"), std::string::npos) << issues[0].detail;
  EXPECT_TRUE(issues[0].skipped);
}

TEST(DatasetBadInput, UnsortedRowsAreSortedDuplicatesSkipped) {
  const std::string dir = minimalDataset("unsorted");
  fs::copy_file(dir + "/cam0/data/1000000000000000000.png", dir + "/cam0/data/x.png");
  writeText(dir + "/cam0/data.csv",
            "#timestamp [ns],filename\n"
            "1000000000033000000,1000000000033000000.png\n"
            "1000000000000000000,1000000000000000000.png\n"
            "1000000000033000000,x.png\n");
  const Dataset ds = loadDataset(dir);
  const auto& frames = ds.cameras[0].frames;
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].timestamp_ns, 1000000000000000000LL);
  EXPECT_EQ(frames[1].filename, "1000000000033000000.png");  // the first of the duplicates
  const auto unsorted = issuesOf(ds, IssueReason::kUnsortedTimestamp);
  ASSERT_EQ(unsorted.size(), 1u);
  EXPECT_EQ(unsorted[0].line, 3);
  EXPECT_FALSE(unsorted[0].skipped);  // sorted into place, used
  const auto dup = issuesOf(ds, IssueReason::kDuplicateTimestamp);
  ASSERT_EQ(dup.size(), 1u);
  EXPECT_EQ(dup[0].line, 4);
  EXPECT_NE(dup[0].detail.find("line 2"), std::string::npos) << dup[0].detail;
}

TEST(DatasetBadInput, UnparsableRowsAreSkippedWithTheirLine) {
  const std::string dir = minimalDataset("unparsable");
  std::ofstream(dir + "/cam0/data.csv", std::ios::app) << "12abc,1000000000000000000.png\n"
                                                       << "1000000000099000000\n"
                                                       << "1000000000099000000,\n";
  writeText(dir + "/joints/data.csv",
            "#timestamp [ns],q0 [rad],q1 [rad],q2 [rad],q3 [rad],q4 [rad],q5 [rad],q6 [rad],"
            "q7 [rad]\n"
            "1000000000000000000,0,0,0,0,0,0,0,0\n"
            "1000000000001000000,0,0,nan,0,0,0,0,0\n"
            "1000000000002000000,0,0,0,0,0,0,0,0.5\n");
  const Dataset ds = loadDataset(dir);
  EXPECT_EQ(ds.cameras[0].frames.size(), 2u);
  const auto bad = issuesOf(ds, IssueReason::kUnparsableRow);
  ASSERT_EQ(bad.size(), 4u);
  EXPECT_EQ(bad[0].line, 4);
  EXPECT_NE(bad[0].detail.find("12abc"), std::string::npos);
  EXPECT_EQ(bad[1].line, 5);
  EXPECT_NE(bad[1].detail.find("cells"), std::string::npos);
  EXPECT_EQ(bad[2].line, 6);
  EXPECT_NE(bad[2].detail.find("empty filename"), std::string::npos);
  EXPECT_NE(bad[3].file.find("joints"), std::string::npos);
  EXPECT_EQ(bad[3].line, 3);
  EXPECT_NE(bad[3].detail.find("q2 [rad]"), std::string::npos) << bad[3].detail;
  ASSERT_EQ(ds.joints.size(), 2u);
  EXPECT_FALSE(ds.has_joint_rates);  // no qd columns: NaN
  EXPECT_TRUE(std::isnan(ds.joints[0].qd[0]));
  EXPECT_EQ(ds.joints[1].q[7], 0.5);
}

TEST(DatasetBadInput, OldJointColumnsWithoutUnitsAreRead) {
  const std::string dir = minimalDataset("bare_columns");
  writeText(dir + "/joints/data.csv",
            "#timestamp [ns],q0,q1,q2,q3,q4,q5,q6,q7\n1,1,2,3,4,5,6,7,8\n2,1,2,3,4,5,6,7,8\n");
  const Dataset ds = loadDataset(dir);
  ASSERT_EQ(ds.joints.size(), 2u);
  EXPECT_EQ(ds.joints[0].q[7], 8.0);
}

TEST(DatasetBadInput, BadHeadersOfOptionalFilesAreReported) {
  const std::string dir = minimalDataset("bad_headers");
  writeText(dir + "/joints/data.csv", "#timestamp [ns],q0,q1\n1,0,0\n");
  writeText(dir + "/groundtruth/data.csv", "#timestamp [ns],box_x [m]\n1,0\n");
  fs::create_directories(dir + "/cam1");
  writeText(dir + "/cam1/data.csv", "#t,f\n");
  const Dataset ds = loadDataset(dir);
  const auto bad = issuesOf(ds, IssueReason::kBadHeader);
  ASSERT_EQ(bad.size(), 3u);
  EXPECT_NE(bad[0].file.find("cam1"), std::string::npos);
  EXPECT_NE(bad[1].detail.find("q2 [rad]"), std::string::npos) << bad[1].detail;
  EXPECT_NE(bad[2].detail.find("box_y [m]"), std::string::npos) << bad[2].detail;
  EXPECT_FALSE(ds.has_groundtruth);
  EXPECT_EQ(ds.cameras.size(), 1u);
}

TEST(DatasetBadInput, GroundTruthQuaternionMustBeUnit) {
  const std::string dir = minimalDataset("bad_quaternion");
  const std::string header =
      "#timestamp [ns],box_x [m],box_y [m],box_z [m],box_qw,box_qx,box_qy,box_qz,hole_x [m],"
      "hole_y [m],hole_z [m],hole_qw,hole_qx,hole_qy,hole_qz\n";
  writeText(dir + "/groundtruth/data.csv",
            header + "1,0,0,0,1,0,0,0,0,0,0,1,0,0,0\n" + "2,0,0,0,1,0,0,0,0,0,0,0.5,0,0,0\n");
  const Dataset ds = loadDataset(dir);
  ASSERT_EQ(ds.groundtruth.size(), 1u);
  const auto bad = issuesOf(ds, IssueReason::kInvalidValue);
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_EQ(bad[0].line, 3);
  EXPECT_NE(bad[0].detail.find("hole_qw"), std::string::npos) << bad[0].detail;
}

TEST(DatasetBadInput, SensorYamlMissingOrInvalid) {
  const std::string dir = minimalDataset("sensor_yaml");
  Dataset ds = loadDataset(dir);
  EXPECT_TRUE(ds.cameras[0].sensor.has_value());
  writeText(
      dir + "/cam0/sensor.yaml",
      "sensor_type: camera\nT_BS: {cols: 4, rows: 4, data: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}\n"
      "resolution: [640, 480]\ncamera_model: pinhole\nintrinsics: [500, 500, 320]\n"
      "distortion_model: radial-tangential\ndistortion_coefficients: [0, 0, 0, 0]\n");
  ds = loadDataset(dir);
  EXPECT_FALSE(ds.cameras[0].sensor.has_value());
  auto bad = issuesOf(ds, IssueReason::kInvalidSensorYaml);
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_NE(bad[0].detail.find("intrinsics"), std::string::npos) << bad[0].detail;
  EXPECT_EQ(ds.cameras[0].frames.size(), 2u);  // the frames are still read
  writeText(
      dir + "/cam0/sensor.yaml",
      "sensor_type: camera\nT_BS: {cols: 4, rows: 4, data: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}\n"
      "resolution: [640, 480]\ncamera_model: pinhole\nintrinsics: [500, 500, 320, 240]\n"
      "distortion_model: equidistant\ndistortion_coefficients: [0, 0, 0, 0]\n");
  bad = issuesOf(loadDataset(dir), IssueReason::kInvalidSensorYaml);
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_NE(bad[0].detail.find("equidistant"), std::string::npos) << bad[0].detail;
  fs::remove(dir + "/cam0/sensor.yaml");
  EXPECT_EQ(issuesOf(loadDataset(dir), IssueReason::kMissingSensorYaml).size(), 1u);
}

TEST(DatasetBadInput, ImageDecodingReportsEveryBadFile) {
  const std::string dir = minimalDataset("images");
  const Dataset ds = loadDataset(dir);
  Frame frame = ds.cameras[0].frames[0];
  EXPECT_TRUE(loadFrameImage(frame).ok);
  const std::string good = frame.path;
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string bad = dir + "/cam0/data/bad.png";
  frame.path = bad;
  // Truncated: the first half of a valid PNG.
  std::ofstream(bad, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  FrameImage img = loadFrameImage(frame);
  EXPECT_FALSE(img.ok);
  EXPECT_EQ(img.reason, IssueReason::kTruncatedImage);
  EXPECT_NE(img.detail.find("bad.png"), std::string::npos) << img.detail;
  // Empty.
  std::ofstream(bad, std::ios::binary | std::ios::trunc).flush();
  EXPECT_EQ(loadFrameImage(frame).reason, IssueReason::kEmptyImage);
  // Not an image.
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << "this is not an image at all";
  img = loadFrameImage(frame);
  EXPECT_EQ(img.reason, IssueReason::kUnreadableImage);
  const DatasetIssue issue = issueOf(frame, img);
  EXPECT_TRUE(issue.skipped);
  EXPECT_STREQ(toString(issue.reason), "unreadable_image");
  // Missing.
  fs::remove(bad);
  EXPECT_EQ(loadFrameImage(frame).reason, IssueReason::kMissingImage);
}

}  // namespace
}  // namespace samfov::dataset
