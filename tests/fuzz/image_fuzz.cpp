// Image bytes (PNG, JPEG, ... whatever OpenCV decodes) -> grey image -> the AprilTag detector
// with corner refinement, the box pose from its detections, and the hole detector (predicted
// from the box pose when there is one, else the direct search), as `samfov detect` runs them.
// Decoding is capped by OPENCV_IO_MAX_IMAGE_PIXELS (tools/fuzz.sh, ctest), and images are shrunk
// to at most 320 px a side so an exec stays in milliseconds.
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fuzz_util.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_model.hpp"
#include "samfov/perception/hole_detector.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const samfov::Scene scene =
      samfov::loadScene(std::string(SAMFOV_SOURCE_DIR) + "/models/scene.yaml");
  static samfov::AprilTagDetector detector([] {
    samfov::AprilTagParams p;
    p.decimate = 1.0;  // small images: full resolution
    p.refine_corners = true;
    return p;
  }());
  return samfov::fuzz::guarded([&] {
    const std::vector<std::uint8_t> bytes(data, data + size);
    cv::Mat image;
    try {
      image = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception&) {
      return;  // OpenCV's own refusal of a corrupt file (detect reports it as unreadable)
    }
    if (image.empty()) return;
    const int side = std::max(image.cols, image.rows);
    if (side > 320) {
      // The size given, at least 1 px a side: a scale alone rounds a 1000 x 3 image to 320 x 0,
      // which cv::resize refuses (the harness's own bug, found by the fuzzer).
      const double s = 320.0 / side;
      const cv::Size shrunk(std::max(1, static_cast<int>(std::lround(image.cols * s))),
                            std::max(1, static_cast<int>(std::lround(image.rows * s))));
      cv::resize(image, image, shrunk, 0, 0, cv::INTER_AREA);
    }
    if (image.cols < 1 || image.rows < 1) return;
    const samfov::GrayImageView view{image.data, image.cols, image.rows,
                                     static_cast<int>(image.step)};
    const std::vector<samfov::TagDetection> tags = detector.detect(view);
    const samfov::CameraModel cam = samfov::makePinholeCamera(image.cols, image.rows, 1.0);
    const samfov::BoxPose box = samfov::estimateBoxPose(cam, scene, tags);
    const Eigen::Vector3d up = -Eigen::Vector3d::UnitY();
    samfov::detectHole(cam, scene, view, &box, &up);
  });
}
