// The report plots: the sensor border encloses exactly the image size, and a flagged view is
// drawn (red crosses) and named, on real views of all three calibrations.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "samfov/calibration/calibration_report.hpp"
#include "temp_dir.hpp"
#include "visp_data.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;

using test::kVispDir;
using test::tempDir;

std::string readText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

bool isDark(const cv::Vec3b& p) { return p[0] < 60 && p[1] < 60 && p[2] < 60; }
bool isRed(const cv::Vec3b& p) { return p[2] > 200 && p[1] < 60 && p[0] < 60; }

/// Inside size of the drawn sensor rectangle, found without knowing the layout: the only dark
/// lines at least `min_len` long are the border's, in two groups (top/bottom, left/right) whose
/// gap is the inside. {-1, -1} when there are no such two groups.
cv::Size insideOfLongLines(const cv::Mat& img, int min_w, int min_h) {
  auto inside = [](const std::vector<int>& lines) {
    if (lines.size() < 2) return -1;
    std::size_t split = 0;
    for (std::size_t i = 1; i < lines.size(); ++i)
      if (lines[i] - lines[i - 1] > lines[split + 1] - lines[split]) split = i - 1;
    return lines[split + 1] - lines[split] - 1;
  };
  std::vector<int> rows, cols;
  for (int y = 0; y < img.rows; ++y) {
    int run = 0, best = 0;
    for (int x = 0; x < img.cols; ++x)
      best = std::max(best, run = isDark(img.at<cv::Vec3b>(y, x)) ? run + 1 : 0);
    if (best >= min_w) rows.push_back(y);
  }
  for (int x = 0; x < img.cols; ++x) {
    int run = 0, best = 0;
    for (int y = 0; y < img.rows; ++y)
      best = std::max(best, run = isDark(img.at<cv::Vec3b>(y, x)) ? run + 1 : 0);
    if (best >= min_h) cols.push_back(x);
  }
  return {inside(cols), inside(rows)};
}

int redPixels(const cv::Mat& img) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) n += isRed(img.at<cv::Vec3b>(y, x));
  return n;
}

struct Plots {
  cv::Mat coverage, residuals;
};

Plots readPlots(const std::string& dir) {
  Plots p{cv::imread(dir + "/coverage.png", cv::IMREAD_COLOR),
          cv::imread(dir + "/residuals.png", cv::IMREAD_COLOR)};
  EXPECT_FALSE(p.coverage.empty()) << dir;
  EXPECT_FALSE(p.residuals.empty()) << dir;
  return p;
}

void expectSensorBorder(const Plots& p, int width, int height) {
  for (const cv::Mat* img : {&p.coverage, &p.residuals}) {
    if (img->empty()) continue;
    EXPECT_GT(img->cols, width + 100);  // margins for the axes and the legend
    EXPECT_GT(img->rows, height);
    const cv::Size inside = insideOfLongLines(*img, width, height);
    EXPECT_EQ(inside.width, width);
    EXPECT_EQ(inside.height, height);
  }
}

// OpenCV's 13 sample views with a fixed aspect ratio: left02.jpg is the one outlier (README).
TEST(CalibrationReportPlots, IntrinsicsBorderAndFlaggedView) {
  const std::string dir = tempDir("plots_intrinsics");
  const CalibrationTarget board =
      parseCalibrationTarget("{type: chessboard, rows: 6, cols: 9, square_m: 0.025}", "board");
  const auto views =
      detectViews(board, listImageFiles(std::string(SAMFOV_SOURCE_DIR) +
                                        "/datasets/third_party/opencv-chessboard-left"));
  IntrinsicOptions options;
  options.fix_aspect = true;
  IntrinsicResult result = calibrateIntrinsics(board, views, options);
  std::vector<std::string> outliers;
  for (const auto& v : result.views)
    if (v.status == "outlier") outliers.push_back(fs::path(v.name).filename().string());
  ASSERT_EQ(outliers, std::vector<std::string>{"left02.jpg"});

  writeIntrinsicReport(dir + "/flagged", result, board);
  const Plots flagged = readPlots(dir + "/flagged");
  expectSensorBorder(flagged, 640, 480);
  // Red is reserved for flagged and dropped views: the outlier's crosses, its arrows, its legend.
  EXPECT_GT(redPixels(flagged.coverage), 200);
  EXPECT_GT(redPixels(flagged.residuals), 200);

  for (auto& v : result.views)
    if (v.status == "outlier") v.status = "ok";
  writeIntrinsicReport(dir + "/plain", result, board);
  const Plots plain = readPlots(dir + "/plain");
  expectSensorBorder(plain, 640, 480);
  EXPECT_EQ(redPixels(plain.coverage), 0);
  EXPECT_EQ(redPixels(plain.residuals), 0);
}

CameraModel vispCamera() {
  CameraModel cam;  // franka_camera.xml
  cam.width = 640;
  cam.height = 480;
  cam.fx = 607.5931396484375;
  cam.fy = 607.574951171875;
  cam.cx = 323.46282958984375;
  cam.cy = 243.25529479980469;
  return cam;
}

std::vector<HandEyeView> vispViews(const std::string& folder, const CalibrationTarget& target) {
  TargetDetector detector(target);
  std::vector<HandEyeView> views;
  for (int i = 1; i <= 8; ++i) {
    HandEyeView v;
    v.name = folder + "/franka_image-" + std::to_string(i) + ".png";
    v.observation = detector.detect(loadGrayImage(v.name).view());
    v.T_B_H = test::readVispPose(folder + "/franka_pose_rPe_" + std::to_string(i) + ".yaml");
    views.push_back(v);
  }
  return views;
}

// ViSP's eye-in-hand set as recorded flags nothing (view RMS 2.4 to 10.2 px at the nominal robot
// poses); the same set with one robot pose 2 cm off flags that view in the plots and report.md.
TEST(CalibrationReportPlots, HandEyeFlagsAViewWithAWrongPose) {
  const std::string dir = tempDir("plots_hand_eye");
  const CalibrationTarget board =
      parseCalibrationTarget("{type: chessboard, rows: 6, cols: 9, square_m: 0.0236}", "board");
  std::vector<HandEyeView> views = vispViews(kVispDir + "/data-eye-in-hand", board);
  HandEyeOptions options;
  options.setup = HandEyeSetup::kEyeInHand;
  options.multi_start = false;
  writeHandEyeReport(dir + "/plain", calibrateHandEye(board, vispCamera(), views, options),
                     vispCamera());
  const Plots plain = readPlots(dir + "/plain");
  expectSensorBorder(plain, 640, 480);
  EXPECT_EQ(redPixels(plain.coverage), 0);
  EXPECT_EQ(redPixels(plain.residuals), 0);
  EXPECT_EQ(readText(dir + "/plain/report.md").find("flagged:"), std::string::npos);

  views[2].T_B_H.translation().x() += 0.02;
  const HandEyeResult bad = calibrateHandEye(board, vispCamera(), views, options);
  writeHandEyeReport(dir + "/bad", bad, vispCamera());
  const Plots flagged = readPlots(dir + "/bad");
  expectSensorBorder(flagged, 640, 480);
  EXPECT_GT(redPixels(flagged.coverage), 200);
  EXPECT_GT(redPixels(flagged.residuals), 200);
  const std::string md = readText(dir + "/bad/report.md");
  EXPECT_NE(md.find("flagged: franka_image-3.png"), std::string::npos) << md;
  EXPECT_EQ(md.find("flagged: franka_image-1.png"), std::string::npos) << md;
}

// Eye-to-hand: one tag, 4 points per view; a camera file without an image size still gets a
// border (640 x 480 assumed, said in the plot).
TEST(CalibrationReportPlots, EyeToHandBorder) {
  const std::string dir = tempDir("plots_eye_to_hand");
  const CalibrationTarget tag = parseCalibrationTarget(
      "{type: aprilgrid, rows: 1, cols: 1, tag_size_m: 0.048, spacing_ratio: 0.0, first_id: 10}",
      "tag");
  HandEyeOptions options;
  options.setup = HandEyeSetup::kEyeToHand;
  const HandEyeResult result =
      calibrateHandEye(tag, vispCamera(), vispViews(kVispDir + "/data-eye-to-hand", tag), options);
  writeHandEyeReport(dir + "/sized", result, vispCamera());
  expectSensorBorder(readPlots(dir + "/sized"), 640, 480);
  CameraModel no_size = vispCamera();
  no_size.width = no_size.height = 0;
  writeHandEyeReport(dir + "/unsized", result, no_size);
  expectSensorBorder(readPlots(dir + "/unsized"), 640, 480);
  for (const char* f : {"report.md", "per_view_errors.csv", "coverage.png", "residuals.png"})
    EXPECT_TRUE(fs::exists(dir + "/sized/" + f)) << f;
}

}  // namespace
}  // namespace samfov
