#include "render_test_util.hpp"

#include <opencv2/calib3d.hpp>

namespace samfov::test {

CameraModel testCamera(bool distorted) {
  CameraModel cam;
  cam.name = distorted ? "test_distorted" : "test_pinhole";
  cam.width = 800;
  cam.height = 600;
  cam.fx = 700.0;
  cam.fy = 690.0;
  cam.cx = 403.3;
  cam.cy = 296.8;
  if (distorted) cam.distortion = {-0.12, 0.06, 0.0012, -0.0009, 0.0};
  return cam;
}

cv::Point2d projectWithOpenCv(const CameraModel& cam, const Eigen::Vector3d& p_C, bool distorted) {
  const cv::Matx33d K(cam.fx, 0.0, cam.cx, 0.0, cam.fy, cam.cy, 0.0, 0.0, 1.0);
  cv::Mat dist = cv::Mat::zeros(1, 5, CV_64F);
  if (distorted) {
    for (int i = 0; i < 5; ++i) dist.at<double>(0, i) = cam.distortion[i];
  }
  std::vector<cv::Point3d> object{{p_C.x(), p_C.y(), p_C.z()}};
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, image);
  return image[0];
}

cv::Mat grayMat(const RenderResult& result) {
  cv::Mat image(result.height, result.width, CV_8UC1);
  std::copy(result.gray.begin(), result.gray.end(), image.data);
  return image;
}

}  // namespace samfov::test
