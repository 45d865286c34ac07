// Calibration files read back by perception's loader, report files, and dataset poses by FK.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "samfov/calibration/calibration_report.hpp"
#include "samfov/calibration/robot_poses.hpp"
#include "samfov/core/error.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"
#include "temp_dir.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;

using test::tempDir;

TEST(CalibrationOutput, IntrinsicsYamlAndReportReadBack) {
  const std::string dir = tempDir("out");
  const CalibrationTarget board =
      parseCalibrationTarget("{type: chessboard, rows: 6, cols: 9, square_m: 0.025}", "board");
  const auto views =
      detectViews(board, listImageFiles(std::string(SAMFOV_SOURCE_DIR) +
                                        "/datasets/third_party/opencv-chessboard-left/left0*.jpg"));
  ASSERT_EQ(views.size(), 9u);
  IntrinsicOptions options;
  options.fix_k3 = true;
  const IntrinsicResult result = calibrateIntrinsics(board, views, options);
  EXPECT_EQ(result.camera.distortion[4], 0.0);
  EXPECT_EQ(result.stddev[8], 0.0);
  saveIntrinsicCalibration(dir + "/cam.yaml", result, "left");
  const CameraModel loaded = loadCameraCalibration(dir + "/cam.yaml");
  EXPECT_EQ(loaded.name, "left");
  EXPECT_EQ(loaded.width, 640);
  EXPECT_DOUBLE_EQ(loaded.fx, result.camera.fx);
  EXPECT_DOUBLE_EQ(loaded.cy, result.camera.cy);
  EXPECT_DOUBLE_EQ(loaded.distortion[0], result.camera.distortion[0]);
  EXPECT_TRUE(loaded.T_mount_C.isApprox(Eigen::Isometry3d::Identity()));
  std::ifstream in(dir + "/cam.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("\n---", 10), std::string::npos);  // one YAML document
  for (const char* key : {"rms_px:", "calibration_flags:", "CALIB_FIX_K3",
                          "intrinsics_stddev:", "per_view_rms_px:", "per_view_images:"})
    EXPECT_NE(text.find(key), std::string::npos) << key;
  writeIntrinsicReport(dir + "/report", result, board);
  for (const char* f : {"per_view_errors.csv", "per_view_errors.md", "report.md", "coverage.png",
                        "residuals.png", "undistorted.png"})
    EXPECT_TRUE(fs::exists(dir + "/report/" + f)) << f;
  std::ifstream csv(dir + "/report/per_view_errors.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 10);  // header + 9 views
}

TEST(CalibrationPoses, DatasetPosesAreFkOfInterpolatedJoints) {
  const std::string dir = tempDir("dataset");
  fs::create_directories(dir + "/joints");
  fs::create_directories(dir + "/cam0/data");
  VectorN q0, q1;
  q0 << 0.1, 0.2, 0.5, 0.0, -1.2, 0.1, 0.6, 0.2;
  q1 << 0.3, -0.1, 0.7, 0.2, -1.0, 0.0, 0.9, -0.3;
  {
    std::ofstream j(dir + "/joints/data.csv");
    j << "#timestamp [ns],q0,q1,q2,q3,q4,q5,q6,q7,qd0,qd1,qd2,qd3,qd4,qd5,qd6,qd7\n";
    for (const auto& [t, q] : {std::pair<long long, VectorN>{1000000000000000000LL, q0},
                               std::pair<long long, VectorN>{1000000000100000000LL, q1}}) {
      j << t;
      for (int i = 0; i < kDof; ++i) j << "," << q[i];
      for (int i = 0; i < kDof; ++i) j << ",0";
      j << "\n";
    }
    std::ofstream c(dir + "/cam0/data.csv");
    c << "#timestamp [ns],filename\n1000000000000000000,a.png\n1000000000025000000,b.png\n";
  }
  const RobotModel model = loadUrdf(defaultUrdfPath());
  const auto poses = posesFromDataset(dir, "cam0", HandEyeSetup::kEyeToHand, model);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(fs::path(poses[1].image).filename().string(), "b.png");
  RobotData data;
  const VectorN q_b = 0.75 * q0 + 0.25 * q1;  // 25 ms of 100 ms
  forwardKinematics(model, data, q_b);
  const Eigen::Isometry3d T_B_E = framePose(model, data, model.platform_frame).inverse() *
                                  framePose(model, data, model.ee_frame);
  EXPECT_TRUE(poses[1].T_B_H.isApprox(T_B_E, 1e-9));
  // The platform-frame pose does not depend on the base yaw q[0].
  VectorN q_yaw = q_b;
  q_yaw[0] += 0.7;
  forwardKinematics(model, data, q_yaw);
  const Eigen::Isometry3d T_B_E_yaw = framePose(model, data, model.platform_frame).inverse() *
                                      framePose(model, data, model.ee_frame);
  EXPECT_TRUE(T_B_E_yaw.isApprox(T_B_E, 1e-9));
  // Eye-in-hand: the flange in the world.
  const auto flange = posesFromDataset(dir, "cam0", HandEyeSetup::kEyeInHand, model);
  forwardKinematics(model, data, q0);
  EXPECT_TRUE(flange[0].T_B_H.isApprox(framePose(model, data, model.flange_frame), 1e-9));
  // An image outside the joint time range is an error naming the line.
  std::ofstream(dir + "/cam0/data.csv") << "#timestamp [ns],filename\n2000000000000000000,c.png\n";
  try {
    posesFromDataset(dir, "cam0", HandEyeSetup::kEyeToHand, model);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outside the joint states"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace samfov
