// Calibration files: OpenCV FileStorage round trip, cv::FileStorage as a peer reader, the default
// calib/ files against the URDF, Kalibr camchain, and error messages that name file and field.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include <opencv2/core.hpp>

#include "samfov/core/error.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_mount.hpp"

namespace samfov {
namespace {

std::string tempPath(const std::string& name) {
  return std::string(SAMFOV_BINARY_DIR) + "/tests/perception_io_" + name;
}

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CameraIo, SaveLoadRoundTripAndOpenCvReadsIt) {
  CameraModel cam;
  cam.name = "test";
  cam.width = 640;
  cam.height = 480;
  cam.fx = 600.25;
  cam.fy = 601.5;
  cam.cx = 320.125;
  cam.cy = 240.75;
  cam.distortion = {-0.1, 0.02, 0.001, -0.002, 0.003};
  cam.T_mount_C.linear() =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  cam.T_mount_C.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  cam.mount_frame = "lwr_flange";
  const std::string path = tempPath("roundtrip.yaml");
  saveCameraCalibration(path, cam, {{"rms_px", 0.25}});
  const CameraModel back = loadCameraCalibration(path);
  EXPECT_EQ(back.width, 640);
  EXPECT_EQ(back.height, 480);
  EXPECT_DOUBLE_EQ(back.fx, cam.fx);
  EXPECT_DOUBLE_EQ(back.cy, cam.cy);
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(back.distortion[i], cam.distortion[i]);
  EXPECT_LT((back.T_mount_C.matrix() - cam.T_mount_C.matrix()).norm(), 1e-12);
  EXPECT_EQ(back.mount_frame, "lwr_flange");

  // Peer: OpenCV's own reader sees the standard keys.
  cv::FileStorage fs(path, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat K, D, T;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  fs["T_F_C"] >> T;
  EXPECT_DOUBLE_EQ(K.at<double>(0, 0), cam.fx);
  EXPECT_DOUBLE_EQ(K.at<double>(1, 2), cam.cy);
  EXPECT_DOUBLE_EQ(D.at<double>(0, 4), 0.003);
  EXPECT_DOUBLE_EQ(T.at<double>(1, 3), -0.2);
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 640);
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["rms_px"]), 0.25);
}

TEST(CameraIo, DefaultCalibrationsMatchTheUrdfCameraFrames) {
  const RobotModel model = loadUrdf(defaultUrdfPath());
  RobotData data;
  forwardKinematics(model, data, VectorN::Zero());
  const Eigen::Isometry3d T_W_B = framePose(model, data, model.platform_frame);
  const Eigen::Isometry3d T_W_F = framePose(model, data, model.flange_frame);
  const Eigen::Isometry3d T_W_C0 = framePose(model, data, model.cam0_frame);
  const Eigen::Isometry3d T_W_C1 = framePose(model, data, model.cam1_frame);

  const std::string dir = std::string(SAMFOV_SOURCE_DIR) + "/calib/";
  const CameraModel cam0 = loadCameraCalibration(dir + "cam0.yaml");
  EXPECT_EQ(cam0.width, 1280);
  EXPECT_EQ(cam0.height, 960);
  EXPECT_NEAR(cam0.horizontalFovRad() * 180.0 / M_PI, 70.0, 1.0);
  EXPECT_EQ(cam0.mount_frame, "platform");
  EXPECT_LT((cam0.T_mount_C.matrix() - (T_W_B.inverse() * T_W_C0).matrix()).norm(), 1e-9);

  const CameraModel cam1 = loadCameraCalibration(dir + "cam1.yaml");
  EXPECT_EQ(cam1.width, 640);
  EXPECT_EQ(cam1.height, 480);
  EXPECT_EQ(cam1.mount_frame, "lwr_flange");
  EXPECT_LT((cam1.T_mount_C.matrix() - (T_W_F.inverse() * T_W_C1).matrix()).norm(), 1e-5);

  // Distortion is small: at the image corner it moves a pixel by less than 5% of the radius.
  for (const CameraModel* cam : {&cam0, &cam1}) {
    const Eigen::Vector2d corner(0.0, 0.0);
    const Eigen::Vector2d undist = undistortPixel(*cam, corner);
    const double r = (corner - Eigen::Vector2d(cam->cx, cam->cy)).norm();
    EXPECT_GT((undist - corner).norm(), 0.5);
    EXPECT_LT((undist - corner).norm(), 0.05 * r);
  }
}

const char* kValidCalibration = R"(%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
)";

TEST(CameraIo, ErrorsNameTheFileAndTheField) {
  const std::string missing = tempPath("does_not_exist.yaml");
  EXPECT_NE(errorOf([&] { loadCameraCalibration(missing); }).find(missing), std::string::npos);

  auto expectFieldError = [&](const std::string& name, std::string text, const std::string& field) {
    const std::string path = tempPath(name);
    writeText(path, text);
    const std::string message = errorOf([&] { loadCameraCalibration(path); });
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(field), std::string::npos) << message;
  };
  std::string text = kValidCalibration;
  EXPECT_NO_THROW(([&] {
    writeText(tempPath("valid.yaml"), text);
    loadCameraCalibration(tempPath("valid.yaml"));
  })());

  std::string no_matrix = text.substr(0, text.find("camera_matrix"));
  no_matrix += text.substr(text.find("distortion_coefficients"));
  expectFieldError("no_matrix.yaml", no_matrix, "camera_matrix");

  std::string bad_width = text;
  bad_width.replace(bad_width.find("640"), 3, "-5");
  expectFieldError("bad_width.yaml", bad_width, "image_width");

  std::string bad_dist = text;
  bad_dist.replace(bad_dist.find("cols: 5"), 7, "cols: 3");
  bad_dist.replace(bad_dist.find("[ 0., 0., 0., 0., 0. ]"), 22, "[ 0., 0., 0. ]");
  expectFieldError("bad_dist.yaml", bad_dist, "distortion_coefficients");

  expectFieldError("not_rigid.yaml",
                   text +
                       "T_B_C: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n   data: [ 2., "
                       "0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1. ]\n",
                   "T_B_C");
  expectFieldError("bad_fx.yaml", std::string(text).replace(text.find("500., 0., 320."), 4, "-500"),
                   "camera_matrix");
  expectFieldError("garbage.yaml", "%YAML:1.0\n---\n: [ {\n", "");
}

// An intrinsics-only file (what `samfov calib intrinsics` writes) loads, but every user that
// places the camera on the robot refuses it by name; a mount without its extrinsic is refused
// at load, so no file yields a silent identity pose.
TEST(CameraIo, ExtrinsicsAreStatedOrRefused) {
  const std::string intrinsics = tempPath("intrinsics_only.yaml");
  writeText(intrinsics, kValidCalibration);
  const CameraModel cam = loadCameraCalibration(intrinsics);
  EXPECT_TRUE(cam.mount_frame.empty());
  const std::string message =
      errorOf([&] { requireExtrinsics(cam, intrinsics, "samfov render", "platform"); });
  EXPECT_NE(message.find(intrinsics), std::string::npos) << message;
  EXPECT_NE(message.find("T_B_C: missing"), std::string::npos) << message;
  EXPECT_NE(errorOf([&] { requireExtrinsics(cam, intrinsics, "x", "lwr_flange"); }).find("T_F_C"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { cameraMountFrame(RobotModel{}, cam); }).find("no extrinsics"),
            std::string::npos);

  // Saving an unmounted camera keeps it intrinsics-only (no identity T_B_C is written).
  const std::string resaved = tempPath("intrinsics_resaved.yaml");
  saveCameraCalibration(resaved, cam);
  EXPECT_TRUE(loadCameraCalibration(resaved).mount_frame.empty());

  const std::string mount_only = tempPath("mount_only.yaml");
  writeText(mount_only, kValidCalibration + std::string("mount_frame: platform\n"));
  EXPECT_NE(errorOf([&] { loadCameraCalibration(mount_only); }).find("T_B_C: missing"),
            std::string::npos);

  const std::string flange_T =
      "T_F_C: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n   data: [ 1., 0., 0., 0., 0., "
      "1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1. ]\n";
  const std::string disagree = tempPath("mount_disagrees.yaml");
  writeText(disagree, kValidCalibration + flange_T + "mount_frame: platform\n");
  EXPECT_NE(errorOf([&] { loadCameraCalibration(disagree); }).find("disagrees"), std::string::npos);
  const std::string flange = tempPath("flange.yaml");
  writeText(flange, kValidCalibration + flange_T);
  const CameraModel on_flange = loadCameraCalibration(flange);
  EXPECT_EQ(on_flange.mount_frame, "lwr_flange");
  EXPECT_NO_THROW(requireExtrinsics(on_flange, flange, "x", "lwr_flange"));
  EXPECT_NE(errorOf([&] {
              requireExtrinsics(on_flange, flange, "x", "platform");
            }).find("mount_frame is 'lwr_flange'"),
            std::string::npos);
}

TEST(CameraIo, ReadsKalibrCamchain) {
  const std::string path = tempPath("camchain.yaml");
  writeText(path, R"(cam0:
  camera_model: pinhole
  intrinsics: [461.629, 460.152, 362.680, 246.049]
  distortion_model: radtan
  distortion_coeffs: [-0.27695497, 0.06712482, 0.00087538, 0.00011556]
  T_cam_imu:
  - [0.01779318, 0.99967549, -0.01822936, 0.07008565]
  - [-0.9998017, 0.01795239, 0.00860714, -0.01771023]
  - [0.00893160, 0.01807260, 0.99979678, 0.00399246]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [1]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
cam1:
  camera_model: pinhole
  intrinsics: [460.0, 459.0, 370.0, 250.0]
  distortion_model: radtan
  distortion_coeffs: [-0.27, 0.06, 0.0, 0.0]
  T_cn_cnm1:
  - [1.0, 0.0, 0.0, -0.11]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  resolution: [752, 480]
)");
  const auto cams = loadKalibrCamchain(path);
  ASSERT_EQ(cams.size(), 2u);
  EXPECT_EQ(cams[0].camera.name, "cam0");
  EXPECT_DOUBLE_EQ(cams[0].camera.fx, 461.629);
  EXPECT_DOUBLE_EQ(cams[0].camera.cy, 246.049);
  EXPECT_DOUBLE_EQ(cams[0].camera.distortion[3], 0.00011556);
  EXPECT_DOUBLE_EQ(cams[0].camera.distortion[4], 0.0);
  EXPECT_EQ(cams[0].camera.width, 752);
  ASSERT_TRUE(cams[0].has_T_cam_imu);
  EXPECT_NEAR(cams[0].T_cam_imu.translation().x(), 0.07008565, 1e-6);
  EXPECT_FALSE(cams[1].has_T_cam_imu);
  ASSERT_TRUE(cams[1].has_T_cn_cnm1);
  EXPECT_DOUBLE_EQ(cams[1].T_cn_cnm1.translation().x(), -0.11);

  const std::string bad = tempPath("camchain_bad.yaml");
  writeText(bad, "cam0:\n  camera_model: omni\n  intrinsics: [1, 1, 1, 1]\n");
  const std::string message = errorOf([&] { loadKalibrCamchain(bad); });
  EXPECT_NE(message.find(bad), std::string::npos) << message;
  EXPECT_NE(message.find("camera_model"), std::string::npos) << message;
}

}  // namespace
}  // namespace samfov
