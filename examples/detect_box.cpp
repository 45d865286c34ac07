// Example: find the AprilTag box in a camera image and estimate its pose T_C_O in the camera
// frame, from every detected corner of the box's tags at once (one PnP, refined with Ceres).
//
// Run (from a build tree or an install; any image of the scene works, e.g. one samfov renders):
//   build/bin/samfov render --camera cam0 --q 0,0,-16.2,0,68.3,0,84.5,0 --deg --gray --out
//   cam0.png build/examples/detect_box cam0.png [CAMERA.yaml [SCENE.yaml]]
// CAMERA.yaml defaults to calib/cam0.yaml and SCENE.yaml (the box, its tags and their sizes) to
// models/scene.yaml, both of samfov's data folder. Output: examples/README.md.
#include <cmath>
#include <iomanip>
#include <iostream>

#include "samfov/core/error.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/default_camera_path.hpp"
#include "samfov/perception/image_io.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::cerr << "usage: detect_box IMAGE [CAMERA.yaml [SCENE.yaml]]\n";
    return 2;
  }
  try {
    const samfov::GrayImage image = samfov::loadGrayImage(argv[1]);
    // The intrinsics and lens distortion the image was taken with: the pose is fitted on the
    // distorted reprojection of the corners.
    const samfov::CameraModel camera =
        samfov::loadCameraCalibration(argc > 2 ? argv[2] : samfov::defaultCameraPath("cam0"));
    const samfov::Scene scene = samfov::loadScene(argc > 3 ? argv[3] : samfov::defaultScenePath());

    // Whole-image detection. The closed loop uses TrackedTagDetector, which searches around the
    // last detections first (faster at 30 Hz).
    samfov::AprilTagParams params;
    params.family = scene.family;
    params.refine_corners = true;  // sub-pixel edge fit: better corners, better pose
    samfov::AprilTagDetector detector(params);
    const std::vector<samfov::TagDetection> tags = detector.detect(image.view());
    std::cout << argv[1] << ": " << image.width << "x" << image.height << ", " << tags.size()
              << " tag(s):";
    for (const samfov::TagDetection& tag : tags) std::cout << " " << tag.id;
    std::cout << "\n";

    // Tags that are not on the box (not in the scene) are ignored; tags the pose says should
    // be visible but were not detected are reported as occluded.
    const samfov::BoxPose box = samfov::estimateBoxPose(camera, scene, tags);
    std::cout << "box pose: " << samfov::toString(box.status) << "\n";
    if (box.status == samfov::BoxPoseStatus::kNoTags) return 3;
    const Eigen::Vector3d p = box.T_C_O.translation();
    std::cout << std::fixed << std::setprecision(4);
    const Eigen::AngleAxisd rotation(box.T_C_O.linear());
    std::cout << "T_C_O translation [m]: " << p.x() << " " << p.y() << " " << p.z() << "\n"
              << "T_C_O rotation: " << rotation.angle() * 180.0 / M_PI << " deg about ["
              << rotation.axis().transpose() << "]\n"
              << "distance " << p.norm() << " m, reprojection rms " << box.rms_px << " px over "
              << box.num_points
              << " corners, translation sigma [mm]: " << 1e3 * std::sqrt(box.covariance(3, 3))
              << " " << 1e3 * std::sqrt(box.covariance(4, 4)) << " "
              << 1e3 * std::sqrt(box.covariance(5, 5)) << "\n";
    std::cout << "occluded tags:";
    for (int id : box.occluded_tags) std::cout << " " << id;
    std::cout << "\n";
    return box.ok() ? 0 : 3;
  } catch (const samfov::Error& e) {
    std::cerr << "detect_box: " << e.what() << "\n";
    return 1;
  }
}
