// Planar targets: chessboard corners found by OpenCV land on the true projection; depth and
// labels agree with the plane's geometry; noise, exposure and blur behave as specified.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "render_test_util.hpp"
#include "samfov/core/error.hpp"

namespace samfov {
namespace {

using test::grayMat;
using test::projectWithOpenCv;
using test::testCamera;

constexpr int kSquaresX = 9, kSquaresY = 7;
constexpr double kSquare = 0.03, kMargin = 0.03;

// The board centred on a point in front of the camera, rotated by `angle_deg` about `axis`.
Eigen::Isometry3d boardPose(const PlanarTexture& board, const Eigen::Vector3d& centre_C,
                            double angle_deg, const Eigen::Vector3d& axis) {
  Eigen::Isometry3d T_C_T = Eigen::Isometry3d::Identity();
  T_C_T.linear() = Eigen::AngleAxisd(angle_deg * M_PI / 180.0, axis.normalized()).matrix();
  const Eigen::Vector3d centre_T(0.5 * board.width_m, 0.5 * board.height_m, 0.0);
  T_C_T.translation() = centre_C - T_C_T.linear() * centre_T;
  return T_C_T;
}

struct CornerErrors {
  double max_px = 0.0, mean_px = 0.0;
  int count = 0;
};

CornerErrors chessboardErrors(const CameraModel& cam, bool distorted,
                              const Eigen::Isometry3d& T_C_T, const PlanarTexture& board) {
  RenderOptions options;
  options.distort = distorted;
  options.supersample = 3;
  RenderResult result;
  result = renderPlanarTarget(cam, T_C_T, board, options);
  const cv::Mat gray = grayMat(result);
  std::vector<cv::Point2f> found;
  const cv::Size pattern(kSquaresX - 1, kSquaresY - 1);
  const bool ok = cv::findChessboardCorners(
      gray, pattern, found, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  EXPECT_TRUE(ok) << "findChessboardCorners failed";
  CornerErrors errors;
  if (!ok) return errors;
  cv::cornerSubPix(gray, found, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 200, 1e-5));
  std::vector<cv::Point2d> truth;
  for (const Eigen::Vector3d& p_T :
       chessboardCornersInTarget(kSquaresX, kSquaresY, kSquare, kMargin)) {
    truth.push_back(projectWithOpenCv(cam, T_C_T * p_T, distorted));
  }
  for (const cv::Point2f& f : found) {
    double best = 1e9;
    for (const cv::Point2d& t : truth) best = std::min(best, std::hypot(f.x - t.x, f.y - t.y));
    errors.max_px = std::max(errors.max_px, best);
    errors.mean_px += best;
    ++errors.count;
  }
  errors.mean_px /= std::max(1, errors.count);
  return errors;
}

class PlanarTargetTest : public ::testing::TestWithParam<bool> {};

TEST_P(PlanarTargetTest, ChessboardCornersLandOnTheTrueProjection) {
  const bool distorted = GetParam();
  const CameraModel cam = testCamera(distorted);
  const PlanarTexture board = makeChessboardTexture(kSquaresX, kSquaresY, kSquare, kMargin);
  // Views: fronto-parallel near the centre, tilted, and off-axis toward a corner (where the
  // distortion is strong).
  const std::vector<Eigen::Isometry3d> poses = {
      boardPose(board, {0.01, -0.02, 0.55}, 0.0, Eigen::Vector3d::UnitZ()),
      boardPose(board, {-0.03, 0.02, 0.60}, 35.0, Eigen::Vector3d(1.0, 0.4, 0.1)),
      boardPose(board, {0.17, 0.12, 0.65}, 25.0, Eigen::Vector3d(-0.3, 1.0, 0.2)),
      boardPose(board, {-0.15, -0.10, 0.70}, 40.0, Eigen::Vector3d(0.2, 0.3, 1.0)),
  };
  double max_px = 0.0, sum_px = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    CornerErrors e;
    SAMFOV_REQUIRE_RENDER(e = chessboardErrors(cam, distorted, poses[i], board));
    EXPECT_EQ(e.count, (kSquaresX - 1) * (kSquaresY - 1)) << "view " << i;
    EXPECT_LT(e.max_px, 0.1) << "view " << i << " mean " << e.mean_px;
    max_px = std::max(max_px, e.max_px);
    sum_px += e.mean_px * e.count;
    count += e.count;
  }
  std::printf("[ figures  ] chessboard corners (%s): %d corners, max %.4f px, mean %.4f px\n",
              distorted ? "distorted" : "pinhole", count, max_px, sum_px / std::max(1, count));
}

INSTANTIATE_TEST_SUITE_P(Cameras, PlanarTargetTest, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "Distorted" : "Pinhole"; });

// Depth equals the ray-plane intersection and labels follow the target's outline, for every
// pixel whose ray lies clearly inside or outside the target.
TEST(PlanarTarget, DepthAndLabelsMatchThePlaneGeometry) {
  for (const bool distorted : {false, true}) {
    const CameraModel cam = testCamera(distorted);
    const PlanarTexture board = makeChessboardTexture(kSquaresX, kSquaresY, kSquare, kMargin);
    for (const double tilt_deg : {0.0, 30.0}) {
      const Eigen::Isometry3d T_C_T =
          boardPose(board, {0.02, 0.01, 0.8}, tilt_deg, Eigen::Vector3d(1.0, 0.5, 0.0));
      RenderOptions options;
      options.distort = distorted;
      RenderResult r;
      SAMFOV_REQUIRE_RENDER(r = renderPlanarTarget(cam, T_C_T, board, options));
      ASSERT_EQ(r.width, cam.width);
      ASSERT_EQ(r.height, cam.height);
      // Pixel rays by OpenCV's undistortPoints (independent of the renderer's own inverse).
      std::vector<cv::Point2d> pixels, rays;
      for (int v = 0; v < cam.height; ++v) {
        for (int u = 0; u < cam.width; ++u) pixels.emplace_back(u, v);
      }
      const cv::Matx33d K(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
      cv::Mat dist = cv::Mat::zeros(1, 5, CV_64F);
      if (distorted) {
        for (int i = 0; i < 5; ++i) dist.at<double>(0, i) = cam.distortion[i];
      }
      cv::undistortPoints(
          pixels, rays, K, dist, cv::noArray(), cv::noArray(),
          cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-12));
      const Eigen::Vector3d n_C = T_C_T.linear().col(2);
      const Eigen::Vector3d o_C = T_C_T.translation();
      const Eigen::Isometry3d T_T_C = T_C_T.inverse();
      const double edge_band = 0.004;  // metres: ~3 px at this range
      int inside = 0, outside = 0, centre_checked = 0;
      double max_depth_error = 0.0;
      for (int v = 0; v < cam.height; ++v) {
        for (int u = 0; u < cam.width; ++u) {
          const std::size_t i = static_cast<std::size_t>(v) * cam.width + u;
          const Eigen::Vector3d ray(rays[i].x, rays[i].y, 1.0);
          const double z = n_C.dot(o_C) / n_C.dot(ray);  // ray-plane intersection, along z
          const Eigen::Vector3d p_T = T_T_C * (z * ray);
          const double dx = std::min(p_T.x(), board.width_m - p_T.x());
          const double dy = std::min(p_T.y(), board.height_m - p_T.y());
          const double inset = std::min(dx, dy);
          if (inset > edge_band) {
            ++inside;
            ASSERT_EQ(r.labels[i], kLabelPlanarTarget) << "pixel " << u << "," << v;
            max_depth_error = std::max(max_depth_error, std::abs(r.depth_m[i] - z));
          } else if (inset < -edge_band) {
            ++outside;
            ASSERT_EQ(r.labels[i], kLabelNone) << "pixel " << u << "," << v;
            ASSERT_EQ(r.depth_m[i], 0.0f);
            ASSERT_EQ(r.gray[i], board.background);
          }
          if (tilt_deg == 0.0 && std::abs(u - cam.cx) < 0.5 && std::abs(v - cam.cy) < 0.5) {
            ++centre_checked;
            EXPECT_NEAR(r.depth_m[i], 0.8, 1e-5);
          }
        }
      }
      EXPECT_GT(inside, 50000);
      EXPECT_GT(outside, 50000);
      if (tilt_deg == 0.0) {
        EXPECT_EQ(centre_checked, 1);
      }
      EXPECT_LT(max_depth_error, 2e-5) << "distorted " << distorted << " tilt " << tilt_deg;
    }
  }
}

TEST(PlanarTarget, NoiseIsSeededAndHasTheRequestedSpread) {
  const CameraModel cam = testCamera(true);
  // A uniform mid-grey target filling the view.
  PlanarTexture flat;
  flat.width = flat.height = 4;
  flat.gray.assign(16, 128);
  flat.width_m = flat.height_m = 4.0;
  flat.background = 128;
  Eigen::Isometry3d T_C_T = Eigen::Isometry3d::Identity();
  T_C_T.translation() = Eigen::Vector3d(-2.0, -2.0, 1.0);
  RenderOptions clean;
  RenderOptions noisy = clean;
  noisy.noise_std = 3.0;
  noisy.seed = 42;
  RenderResult a, b, c, base;
  SAMFOV_REQUIRE_RENDER(base = renderPlanarTarget(cam, T_C_T, flat, clean));
  SAMFOV_REQUIRE_RENDER(a = renderPlanarTarget(cam, T_C_T, flat, noisy));
  SAMFOV_REQUIRE_RENDER(b = renderPlanarTarget(cam, T_C_T, flat, noisy));
  noisy.seed = 43;
  SAMFOV_REQUIRE_RENDER(c = renderPlanarTarget(cam, T_C_T, flat, noisy));
  EXPECT_EQ(a.gray, b.gray);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_NE(a.gray, c.gray);
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t i = 0; i < a.gray.size(); ++i) {
    const double d = static_cast<double>(a.gray[i]) - base.gray[i];
    sum += d;
    sum2 += d * d;
  }
  const double n = static_cast<double>(a.gray.size());
  const double mean = sum / n;
  const double stddev = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.05);
  // Rounding to integers adds 1/12 grey level^2 of variance.
  EXPECT_NEAR(stddev, std::sqrt(9.0 + 1.0 / 12.0), 0.05);
  for (std::size_t i = 0; i < base.gray.size(); ++i) ASSERT_EQ(base.gray[i], 128);
}

TEST(PlanarTarget, ExposureScalesAndMotionBlurSmearsAlongItsDirection) {
  const CameraModel cam = testCamera(false);
  const PlanarTexture board = makeChessboardTexture(kSquaresX, kSquaresY, kSquare, kMargin);
  const Eigen::Isometry3d T_C_T = boardPose(board, {0.0, 0.0, 0.6}, 0.0, Eigen::Vector3d::UnitZ());
  RenderOptions options;
  RenderResult full, half, blurred;
  SAMFOV_REQUIRE_RENDER(full = renderPlanarTarget(cam, T_C_T, board, options));
  options.exposure = 0.5;
  SAMFOV_REQUIRE_RENDER(half = renderPlanarTarget(cam, T_C_T, board, options));
  for (std::size_t i = 0; i < full.gray.size(); ++i) {
    ASSERT_NEAR(half.gray[i], 0.5 * full.gray[i], 1.01) << i;
  }
  options.exposure = 1.0;
  options.motion_blur_px = 8.0;
  options.motion_blur_angle_rad = 0.0;  // along +u
  SAMFOV_REQUIRE_RENDER(blurred = renderPlanarTarget(cam, T_C_T, board, options));
  auto gradientEnergy = [&](const RenderResult& r, int du, int dv) {
    double e = 0.0;
    for (int v = 1; v < r.height - 1; ++v) {
      for (int u = 1; u < r.width - 1; ++u) {
        const double g = static_cast<double>(r.grayAt(u + du, v + dv)) - r.grayAt(u, v);
        e += g * g;
      }
    }
    return e;
  };
  // Blur along u weakens the u-gradients (vertical edges) much more than the v-gradients.
  const double ratio_u = gradientEnergy(blurred, 1, 0) / gradientEnergy(full, 1, 0);
  const double ratio_v = gradientEnergy(blurred, 0, 1) / gradientEnergy(full, 0, 1);
  EXPECT_LT(ratio_u, 0.3);
  EXPECT_GT(ratio_v, 0.7);
}

TEST(PlanarTarget, BadInputThrowsSamfovError) {
  CameraModel cam = testCamera(false);
  const PlanarTexture board = makeChessboardTexture(4, 4, 0.03, 0.01);
  const Eigen::Isometry3d T_C_T = boardPose(board, {0.0, 0.0, 0.5}, 0.0, Eigen::Vector3d::UnitZ());
  RenderOptions options;
  options.supersample = 0;
  EXPECT_THROW(renderPlanarTarget(cam, T_C_T, board, options), Error);
  options = RenderOptions();
  options.noise_std = -1.0;
  EXPECT_THROW(renderPlanarTarget(cam, T_C_T, board, options), Error);
  options = RenderOptions();
  cam.width = 0;
  EXPECT_THROW(renderPlanarTarget(cam, T_C_T, board, options), Error);
  cam = testCamera(false);
  cam.fx = std::nan("");
  EXPECT_THROW(renderPlanarTarget(cam, T_C_T, board, options), Error);
  cam = testCamera(false);
  PlanarTexture broken = board;
  broken.gray.resize(3);
  EXPECT_THROW(renderPlanarTarget(cam, T_C_T, broken, options), Error);
  EXPECT_THROW(makeChessboardTexture(1, 5, 0.03, 0.0), Error);
  AprilGridSpec spec;
  spec.family = "tag99h99";
  EXPECT_THROW(makeAprilGridTexture(spec), Error);
  spec.family = "tag36h11";
  spec.first_id = 585;  // tag36h11 has 587 codes
  EXPECT_THROW(makeAprilGridTexture(spec), Error);
}

}  // namespace
}  // namespace samfov
