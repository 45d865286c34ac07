// Camera model: projection against cv::projectPoints, unprojection against cv::undistortPoints,
// Jacobians against central differences.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/calib3d.hpp>

#include "samfov/perception/camera_model.hpp"

namespace samfov {
namespace {

CameraModel testCamera() {
  CameraModel cam;
  cam.width = 1280;
  cam.height = 960;
  cam.fx = 914.0;
  cam.fy = 910.5;
  cam.cx = 641.3;
  cam.cy = 478.2;
  cam.distortion = {-0.12, 0.08, 0.0009, -0.0006, -0.02};
  return cam;
}

std::vector<Eigen::Vector3d> randomPointsInView(const CameraModel& cam, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < count) {
    const double z = 0.3 + 3.0 * u(rng);
    const double x = (u(rng) - 0.5) * cam.width / cam.fx * z;
    const double y = (u(rng) - 0.5) * cam.height / cam.fy * z;
    points.emplace_back(x, y, z);
  }
  return points;
}

TEST(CameraModel, ProjectionMatchesOpenCvProjectPoints) {
  const CameraModel cam = testCamera();
  const auto points = randomPointsInView(cam, 200, 1);
  std::vector<cv::Point3d> object;
  for (const auto& p : points) object.emplace_back(p.x(), p.y(), p.z());
  const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << cam.distortion[0], cam.distortion[1],
                        cam.distortion[2], cam.distortion[3], cam.distortion[4]);
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, image);
  double max_error = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(project(cam, points[i], &uv));
    max_error = std::max(max_error, (uv - Eigen::Vector2d(image[i].x, image[i].y)).norm());
  }
  EXPECT_LT(max_error, 1e-9);
}

TEST(CameraModel, UnprojectionMatchesOpenCvUndistortPointsAndInvertsProjection) {
  const CameraModel cam = testCamera();
  const auto points = randomPointsInView(cam, 200, 2);
  std::vector<cv::Point2d> distorted;
  std::vector<Eigen::Vector2d> uvs;
  for (const auto& p : points) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(project(cam, p, &uv));
    uvs.push_back(uv);
    distorted.emplace_back(uv.x(), uv.y());
  }
  const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << cam.distortion[0], cam.distortion[1],
                        cam.distortion[2], cam.distortion[3], cam.distortion[4]);
  std::vector<cv::Point2d> normalised;
  // OpenCV's iterative undistortion with a tight criterion is the peer.
  cv::undistortPoints(
      distorted, normalised, K, dist, cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-15));
  double max_peer = 0.0, max_roundtrip = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d ray = unproject(cam, uvs[i]);
    EXPECT_DOUBLE_EQ(ray.z(), 1.0);
    max_peer = std::max(max_peer,
                        (ray.head<2>() - Eigen::Vector2d(normalised[i].x, normalised[i].y)).norm());
    max_roundtrip =
        std::max(max_roundtrip, (ray.head<2>() - points[i].head<2>() / points[i].z()).norm());
  }
  EXPECT_LT(max_peer, 1e-6);        // OpenCV's fixed-point iteration stops early
  EXPECT_LT(max_roundtrip, 1e-11);  // ours inverts the model to numerical precision
}

TEST(CameraModel, PointBehindCameraIsRejected) {
  const CameraModel cam = testCamera();
  Eigen::Vector2d uv(-7.0, -7.0);
  EXPECT_FALSE(project(cam, Eigen::Vector3d(0.1, 0.2, -1.0), &uv));
  EXPECT_FALSE(project(cam, Eigen::Vector3d(0.1, 0.2, 0.0), &uv));
  EXPECT_EQ(uv, Eigen::Vector2d(-7.0, -7.0));
}

TEST(CameraModel, ProjectionJacobianMatchesCentralDifferences) {
  const CameraModel cam = testCamera();
  for (const auto& p : randomPointsInView(cam, 50, 3)) {
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(project(cam, p, &uv, &J));
    Eigen::Matrix<double, 2, 3> J_numeric;
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector2d plus, minus;
      Eigen::Vector3d dp = Eigen::Vector3d::Zero();
      dp[k] = h;
      project(cam, p + dp, &plus);
      project(cam, p - dp, &minus);
      J_numeric.col(k) = (plus - minus) / (2 * h);
    }
    EXPECT_LT((J - J_numeric).norm(), 1e-4 * (1.0 + J.norm()));
    // Undistorted projection and its Jacobian.
    const Eigen::Matrix<double, 2, 3> Ju = projectUndistortedJacobian(cam, p);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dp = Eigen::Vector3d::Zero();
      dp[k] = h;
      const Eigen::Vector2d d =
          (projectUndistorted(cam, p + dp) - projectUndistorted(cam, p - dp)) / (2 * h);
      EXPECT_NEAR((Ju.col(k) - d).norm(), 0.0, 1e-4);
    }
  }
}

TEST(CameraModel, IntrinsicsJacobianMatchesCentralDifferences) {
  const CameraModel cam = testCamera();
  for (const auto& p : randomPointsInView(cam, 20, 4)) {
    const Eigen::Matrix<double, 2, 9> J = projectIntrinsicsJacobian(cam, p);
    for (int k = 0; k < 9; ++k) {
      const double h = k < 4 ? 1e-4 : 1e-7;
      auto perturbed = [&](double delta) {
        CameraModel c = cam;
        double* params[9] = {&c.fx,
                             &c.fy,
                             &c.cx,
                             &c.cy,
                             &c.distortion[0],
                             &c.distortion[1],
                             &c.distortion[2],
                             &c.distortion[3],
                             &c.distortion[4]};
        *params[k] += delta;
        Eigen::Vector2d uv;
        project(c, p, &uv);
        return uv;
      };
      const Eigen::Vector2d d = (perturbed(h) - perturbed(-h)) / (2 * h);
      EXPECT_NEAR((J.col(k) - d).norm(), 0.0, 1e-5 * (1.0 + d.norm())) << "column " << k;
    }
  }
}

TEST(CameraModel, DistortionJacobianMatchesCentralDifferences) {
  const CameraModel cam = testCamera();
  const Eigen::Vector2d xy(0.31, -0.27);
  const Eigen::Matrix2d J = distortNormalizedJacobian(cam, xy);
  const double h = 1e-7;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    d[k] = h;
    const Eigen::Vector2d numeric =
        (distortNormalized(cam, xy + d) - distortNormalized(cam, xy - d)) / (2 * h);
    EXPECT_NEAR((J.col(k) - numeric).norm(), 0.0, 1e-7);
  }
}

TEST(CameraModel, ScaledCameraKeepsPixelCentreConvention) {
  // Halving an image averages 2x2 blocks: the new pixel (0,0) covers old pixels 0 and 1, so its
  // centre is the old 0.5. A point at old pixel u maps to (u + 0.5) / 2 - 0.5.
  CameraModel cam = testCamera();
  cam.distortion = {0, 0, 0, 0, 0};
  const CameraModel half = scaledCamera(cam, 0.5);
  const Eigen::Vector3d p(0.2, -0.1, 1.3);
  const Eigen::Vector2d full_uv = projectUndistorted(cam, p);
  const Eigen::Vector2d half_uv = projectUndistorted(half, p);
  EXPECT_NEAR(half_uv.x(), (full_uv.x() + 0.5) / 2 - 0.5, 1e-12);
  EXPECT_NEAR(half_uv.y(), (full_uv.y() + 0.5) / 2 - 0.5, 1e-12);
  EXPECT_EQ(half.width, 640);
}

TEST(CameraModel, PinholeFactoryGivesRequestedFieldOfView) {
  const CameraModel cam = makePinholeCamera(1280, 960, 70.0 * M_PI / 180.0);
  EXPECT_NEAR(cam.horizontalFovRad(), 70.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(cam.cx, 639.5);
  // The image's left edge (u = -0.5) and right edge (u = width - 0.5) are at -/+ tan(hfov/2).
  EXPECT_NEAR(unproject(cam, Eigen::Vector2d(-0.5, cam.cy)).x(), -std::tan(35.0 * M_PI / 180.0),
              1e-12);
  EXPECT_NEAR(unproject(cam, Eigen::Vector2d(1279.5, cam.cy)).x(), std::tan(35.0 * M_PI / 180.0),
              1e-12);
}

}  // namespace
}  // namespace samfov
