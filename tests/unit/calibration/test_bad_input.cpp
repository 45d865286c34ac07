// Bad input: each case gives one clear samfov::Error (and the CLI a partial report).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "samfov/calibration/calibration_report.hpp"
#include "samfov/calibration/robot_poses.hpp"
#include "samfov/core/error.hpp"
#include "temp_dir.hpp"
#include "visp_data.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;

using test::tempDir;

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const std::string kBoard = "{type: chessboard, rows: 6, cols: 9, square_m: 0.0236}";
const std::string kSamfov = std::string(SAMFOV_BINARY_DIR) + "/bin/samfov";

TEST(CalibrationBadInput, NoImages) {
  const std::string dir = tempDir("empty");
  const std::string msg = errorOf([&] { listImageFiles(dir); });
  EXPECT_NE(msg.find("no image files"), std::string::npos) << msg;
  EXPECT_NE(msg.find(dir), std::string::npos) << msg;
  EXPECT_NE(errorOf([&] { listImageFiles(dir + "/*.png"); }).find("no image files"),
            std::string::npos);
}

TEST(CalibrationBadInput, ImagesWithoutTargetGiveAnErrorAndAPartialReport) {
  const std::string dir = tempDir("blank");
  GrayImage blank;
  blank.width = 320;
  blank.height = 240;
  blank.pixels.assign(320 * 240, 128);
  for (int i = 0; i < 4; ++i) saveGrayImagePng(dir + "/blank" + std::to_string(i) + ".png", blank);
  const CalibrationTarget board = parseCalibrationTarget(kBoard, "board");
  const std::vector<CalibrationView> views = detectViews(board, listImageFiles(dir));
  ASSERT_EQ(views.size(), 4u);
  for (const auto& v : views) EXPECT_FALSE(v.observation.has_value());
  const std::string msg = errorOf([&] { calibrateIntrinsics(board, views); });
  EXPECT_NE(msg.find("only 0 usable views of 4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not found in 4"), std::string::npos) << msg;

  // The CLI exits non-zero with one error line and leaves a partial report.
  const std::string target = dir + "/board.yaml";
  writeText(target, kBoard);
  const std::string report = dir + "/report";
  const std::string cmd = kSamfov + " calib intrinsics --quiet --images " + dir + " --target " +
                          target + " --out " + dir + "/out.yaml --report " + report + " 2> " + dir +
                          "/stderr.txt";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  std::ifstream err(dir + "/stderr.txt");
  const std::string text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("samfov calib: error:"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(report + "/report.md"));
  EXPECT_TRUE(fs::exists(report + "/per_view_errors.csv"));
  EXPECT_FALSE(fs::exists(dir + "/out.yaml"));
}

TEST(CalibrationBadInput, MismatchedPoseAndImageCounts) {
  const std::string dir = tempDir("mismatch");
  writeText(dir + "/poses.csv",
            "image,tx,ty,tz,qx,qy,qz,qw\na.png,0,0,0,0,0,0,1\nb.png,0,0,0,0,0,0,1\n"
            "c.png,0,0,0,0,0,0,1\n");
  const auto poses = readPosesCsv(dir + "/poses.csv");
  const std::string msg = errorOf([&] {
    matchPosesToImages(poses, {dir + "/a.png", dir + "/b.png"}, "poses.csv");
  });
  EXPECT_NE(msg.find("3 poses but 2 images"), std::string::npos) << msg;
  const std::string missing = errorOf([&] {
    matchPosesToImages(poses, {dir + "/a.png", dir + "/b.png", dir + "/x.png"}, "p");
  });
  EXPECT_NE(missing.find("no pose for image 'x.png'"), std::string::npos) << missing;
}

TEST(CalibrationBadInput, MalformedPosesCsv) {
  const std::string dir = tempDir("csv");
  writeText(dir + "/missing.csv", "image,tx,ty,tz,qx,qy,qz\na.png,0,0,0,0,0,0\n");
  EXPECT_NE(errorOf([&] { readPosesCsv(dir + "/missing.csv"); }).find("qw"), std::string::npos);
  writeText(dir + "/nan.csv", "image,tx,ty,tz,qx,qy,qz,qw\na.png,0,zero,0,0,0,0,1\n");
  const std::string nan = errorOf([&] { readPosesCsv(dir + "/nan.csv"); });
  EXPECT_NE(nan.find("nan.csv"), std::string::npos) << nan;
  EXPECT_NE(nan.find("ty"), std::string::npos) << nan;
  writeText(dir + "/quat.csv", "image,tx,ty,tz,qx,qy,qz,qw\na.png,0,0,0,0,0,0,2\n");
  const std::string quat = errorOf([&] { readPosesCsv(dir + "/quat.csv"); });
  EXPECT_NE(quat.find("norm 2"), std::string::npos) << quat;
  EXPECT_NE(quat.find("line 2"), std::string::npos) << quat;
  writeText(dir + "/short.csv", "image,tx,ty,tz,qx,qy,qz,qw\na.png,0,0,0\n");
  EXPECT_FALSE(errorOf([&] { readPosesCsv(dir + "/short.csv"); }).empty());
  writeText(dir + "/empty.csv", "image,tx,ty,tz,qx,qy,qz,qw\n");
  EXPECT_NE(errorOf([&] { readPosesCsv(dir + "/empty.csv"); }).find("no pose rows"),
            std::string::npos);
}

TEST(CalibrationBadInput, UnknownTargetTypeAndBadFields) {
  const std::string msg =
      errorOf([] { parseCalibrationTarget("{type: circles, rows: 4, cols: 11}", "t.yaml"); });
  EXPECT_NE(msg.find("t.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown target type 'circles'"), std::string::npos) << msg;
  EXPECT_NE(errorOf([] {
              parseCalibrationTarget("{type: chessboard, rows: 6, cols: 9, square: 0.02}", "t");
            }).find("square"),
            std::string::npos);
  EXPECT_NE(errorOf([] {
              parseCalibrationTarget("{type: chessboard, rows: 1, cols: 9, square_m: 0.02}", "t");
            }).find("rows"),
            std::string::npos);
  EXPECT_NE(errorOf([] {
              parseCalibrationTarget(
                  "{type: aprilgrid, rows: 30, cols: 30, tag_size_m: 0.02, spacing_ratio: 0.3}",
                  "t");
            }).find("first_id"),
            std::string::npos);
  EXPECT_FALSE(errorOf([] { loadCalibrationTarget("/nonexistent/target.yaml"); }).empty());
}

std::vector<HandEyeView> vispViews(const CalibrationTarget& board) {
  TargetDetector detector(board);
  std::vector<HandEyeView> views;
  for (int i = 1; i <= 8; ++i) {
    HandEyeView v;
    v.name = test::kVispDir + "/data-eye-in-hand/franka_image-" + std::to_string(i) + ".png";
    v.observation = detector.detect(loadGrayImage(v.name).view());
    v.T_B_H = test::readVispPose(test::kVispDir + "/data-eye-in-hand/franka_pose_rPe_" +
                                 std::to_string(i) + ".yaml");
    views.push_back(v);
  }
  return views;
}

CameraModel vispCamera() {
  CameraModel cam;
  cam.width = 640;
  cam.height = 480;
  cam.fx = 607.5931;
  cam.fy = 607.5750;
  cam.cx = 323.4628;
  cam.cy = 243.2553;
  return cam;
}

TEST(CalibrationBadInput, AllViewsDegenerate) {
  const CalibrationTarget board = parseCalibrationTarget(kBoard, "board");
  std::vector<HandEyeView> views = vispViews(board);
  // Pure translations: every view keeps the first view's orientation.
  for (auto& v : views) v.T_B_H.linear() = views[0].T_B_H.linear();
  const std::string msg = errorOf([&] { calibrateHandEye(board, vispCamera(), views); });
  EXPECT_NE(msg.find("all 8 views are degenerate"), std::string::npos) << msg;
  // Rotations about one axis only: solved, with a warning.
  std::vector<HandEyeView> one_axis = vispViews(board);
  for (std::size_t i = 0; i < one_axis.size(); ++i) {
    one_axis[i].T_B_H.linear() =
        one_axis[0].T_B_H.linear() *
        Eigen::AngleAxisd(0.2 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  // Refined from the first closed form that works: solved, with a warning.
  HandEyeOptions single;
  single.method = HandEyeMethod::kTsai;
  single.multi_start = false;
  const HandEyeResult r = calibrateHandEye(board, vispCamera(), one_axis, single);
  EXPECT_EQ(r.distinct_rotation_axes, 1);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("degenerate motion"), std::string::npos);
  // Without refinement the closed form fails, and the error says why.
  HandEyeOptions options;
  options.refine = false;
  const std::string closed =
      errorOf([&] { calibrateHandEye(board, vispCamera(), one_axis, options); });
  EXPECT_NE(closed.find("degenerate motion"), std::string::npos) << closed;
}

TEST(CalibrationBadInput, TooFewViewsWithTheTarget) {
  const CalibrationTarget board = parseCalibrationTarget(kBoard, "board");
  std::vector<HandEyeView> views = vispViews(board);
  for (std::size_t i = 2; i < views.size(); ++i) views[i].observation.reset();
  const std::string msg = errorOf([&] { calibrateHandEye(board, vispCamera(), views); });
  EXPECT_NE(msg.find("found in only 2 of 8 views"), std::string::npos) << msg;
}

TEST(CalibrationBadInput, UnknownMethod) {
  EXPECT_NE(errorOf([] { parseHandEyeMethod("shah", "--method"); }).find("unknown method 'shah'"),
            std::string::npos);
}

}  // namespace
}  // namespace samfov
