// Intrinsic calibration on OpenCV's own sample views (datasets/third_party/opencv-chessboard-left),
// against plain cv::calibrateCamera run here on the same images as the independent reference.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "samfov/calibration/intrinsic_calibration.hpp"

namespace samfov {
namespace {

const std::string kDir =
    std::string(SAMFOV_SOURCE_DIR) + "/datasets/third_party/opencv-chessboard-left";

struct OpenCvReference {
  cv::Mat K, dist;
  double rms = 0.0;
};

// OpenCV's tutorial recipe (samples/cpp/calibration.cpp): findChessboardCorners, cornerSubPix
// with an 11x11 window, calibrateCamera with CALIB_FIX_ASPECT_RATIO.
OpenCvReference opencvReference() {
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<cv::Point3f> board;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 9; ++c) board.emplace_back(c * 0.025f, r * 0.025f, 0.f);
  cv::Size size;
  for (const std::string& file : listImageFiles(kDir)) {
    const cv::Mat gray = cv::imread(file, cv::IMREAD_GRAYSCALE);
    size = gray.size();
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(gray, cv::Size(9, 6), corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
      continue;
    cv::cornerSubPix(gray, corners, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.0001));
    object_points.push_back(board);
    image_points.push_back(corners);
  }
  OpenCvReference ref;
  ref.K = cv::Mat::eye(3, 3, CV_64F);
  ref.dist = cv::Mat::zeros(1, 5, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  ref.rms = cv::calibrateCamera(object_points, image_points, size, ref.K, ref.dist, rvecs, tvecs,
                                cv::CALIB_FIX_ASPECT_RATIO);
  return ref;
}

CalibrationTarget board() {
  return parseCalibrationTarget("{type: chessboard, rows: 6, cols: 9, square_m: 0.025}", "board");
}

TEST(IntrinsicsReal, OpenCvChessboardLeftMatchesPlainOpenCv) {
  const OpenCvReference ref = opencvReference();
  const std::vector<CalibrationView> views = detectViews(board(), listImageFiles(kDir));
  ASSERT_EQ(views.size(), 13u);
  IntrinsicOptions options;
  options.fix_aspect = true;
  const IntrinsicResult result = calibrateIntrinsics(board(), views, options);
  EXPECT_EQ(result.used_views, 13);
  const CameraModel& cam = result.camera;
  std::printf("samfov: fx %.4f fy %.4f cx %.4f cy %.4f k %.5f %.5f %.6f %.6f %.5f rms %.4f px\n",
              cam.fx, cam.fy, cam.cx, cam.cy, cam.distortion[0], cam.distortion[1],
              cam.distortion[2], cam.distortion[3], cam.distortion[4], result.rms_px);
  std::printf("opencv: fx %.4f fy %.4f cx %.4f cy %.4f k %.5f %.5f %.6f %.6f %.5f rms %.4f px\n",
              ref.K.at<double>(0, 0), ref.K.at<double>(1, 1), ref.K.at<double>(0, 2),
              ref.K.at<double>(1, 2), ref.dist.at<double>(0), ref.dist.at<double>(1),
              ref.dist.at<double>(2), ref.dist.at<double>(3), ref.dist.at<double>(4), ref.rms);
  std::printf("stddev: fx %.4f fy %.4f cx %.4f cy %.4f k1 %.5f k2 %.5f\n", result.stddev[0],
              result.stddev[1], result.stddev[2], result.stddev[3], result.stddev[4],
              result.stddev[5]);
  EXPECT_NEAR(cam.fx, ref.K.at<double>(0, 0), 0.5);
  EXPECT_NEAR(cam.fy, ref.K.at<double>(1, 1), 0.5);
  EXPECT_NEAR(cam.cx, ref.K.at<double>(0, 2), 0.5);
  EXPECT_NEAR(cam.cy, ref.K.at<double>(1, 2), 0.5);
  EXPECT_DOUBLE_EQ(cam.fx, cam.fy);  // --fix-aspect with the default ratio 1
  EXPECT_LT(result.rms_px, 0.45);
  // Distortion: same signs; magnitudes within 10 % of OpenCV's (radial) and within its own
  // standard deviation scale for the small tangential terms.
  for (int i = 0; i < 5; ++i) {
    const double ref_value = ref.dist.at<double>(i);
    const double value = cam.distortion[i];
    SCOPED_TRACE("distortion coefficient " + std::to_string(i));
    EXPECT_EQ(std::signbit(value), std::signbit(ref_value));
    const double tolerance = i == 2 || i == 3 ? 2e-4 : 0.1 * std::abs(ref_value);
    EXPECT_NEAR(value, ref_value, tolerance);
  }
  // Standard deviations are positive, small relative to the values, and fy's is not zero.
  for (int i = 0; i < 4; ++i) {
    EXPECT_GT(result.stddev[i], 0.0);
    EXPECT_LT(result.stddev[i], 5.0);
  }
  for (const IntrinsicViewResult& v : result.views) {
    EXPECT_TRUE(v.used) << v.name;
    EXPECT_EQ(v.point_count, 54);
    EXPECT_LT(v.rms_px, 1.5) << v.name;  // left02 has 1.22 px with OpenCV's 11 px window
  }
}

TEST(IntrinsicsReal, OurRmsEqualsOpenCvsOnTheSameCorners) {
  IntrinsicOptions options;
  options.fix_aspect = true;
  const IntrinsicResult result =
      calibrateIntrinsics(board(), detectViews(board(), listImageFiles(kDir)), options);
  // Our RMS, recomputed with our own projection, equals the one cv::calibrateCamera reports.
  EXPECT_NEAR(result.rms_px, result.opencv_rms_px, 1e-6);
}

// Smaller adaptive corner windows plus the robust Ceres refinement: the corners fit the model
// far better (RMS halves), and the intrinsics move by a few pixels from OpenCV's sample recipe,
// whose 23 x 23 px window reaches the neighbouring corners on these small squares.
TEST(IntrinsicsReal, AdaptiveWindowAndRobustRefinement) {
  const OpenCvReference ref = opencvReference();
  TargetDetectorOptions detector;
  detector.subpixel_half_window = 0;
  IntrinsicOptions options;
  options.fix_aspect = true;
  options.refine = true;
  const IntrinsicResult result =
      calibrateIntrinsics(board(), detectViews(board(), listImageFiles(kDir), detector), options);
  const CameraModel& cam = result.camera;
  std::printf(
      "adaptive+ceres: fx %.4f cx %.4f cy %.4f k %.5f %.5f %.6f %.6f %.5f rms %.4f px; "
      "sigma fx %.3f cx %.3f cy %.3f\n",
      cam.fx, cam.cx, cam.cy, cam.distortion[0], cam.distortion[1], cam.distortion[2],
      cam.distortion[3], cam.distortion[4], result.rms_px, result.stddev[0], result.stddev[2],
      result.stddev[3]);
  EXPECT_TRUE(result.refined);
  EXPECT_LT(result.rms_px, 0.25);
  EXPECT_LT(result.rms_px, 0.6 * ref.rms);
  EXPECT_NEAR(cam.fx, ref.K.at<double>(0, 0), 5.0);
  EXPECT_NEAR(cam.cx, ref.K.at<double>(0, 2), 2.0);
  EXPECT_NEAR(cam.cy, ref.K.at<double>(1, 2), 3.0);
  EXPECT_NEAR(cam.distortion[0], ref.dist.at<double>(0), 0.03);  // k1, the dominant term
}

TEST(IntrinsicsReal, OutlierViewIsReportedAndDroppedByThreshold) {
  std::vector<CalibrationView> views = detectViews(board(), listImageFiles(kDir));
  // Corrupt one view with a deterministic +-3 px jitter (a bad detection).
  for (std::size_t i = 0; i < views[4].observation->uv.size(); ++i) {
    views[4].observation->uv[i] += Eigen::Vector2d(1.5 * (static_cast<int>(i * 7 % 5) - 2),
                                                   1.5 * (static_cast<int>(i * 3 % 5) - 2));
  }
  IntrinsicOptions options;
  options.fix_aspect = true;
  const IntrinsicResult kept = calibrateIntrinsics(board(), views, options);
  EXPECT_EQ(kept.views[4].status, "outlier");
  EXPECT_FALSE(kept.warnings.empty());
  options.max_view_rms_px = 2.0;
  const IntrinsicResult dropped = calibrateIntrinsics(board(), views, options);
  EXPECT_EQ(dropped.views[4].status, "dropped");
  EXPECT_FALSE(dropped.views[4].used);
  EXPECT_EQ(dropped.used_views, 12);
  EXPECT_LT(dropped.rms_px, kept.rms_px);
}

}  // namespace
}  // namespace samfov
