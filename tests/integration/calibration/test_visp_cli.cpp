// The two ViSP examples of calib/README.md and README.md (samfov calib hand-eye and eye-to-hand
// on ViSP's Franka data, converted by tools/convert_visp_hand_eye.py), run exactly as documented
// from the repository root, against ViSP's published eMc and rMc.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>

#include "common/cli_runner.hpp"
#include "samfov/calibration/robot_poses.hpp"
#include "samfov/core/rotation.hpp"
#include "samfov/perception/camera_io.hpp"
#include "unit/calibration/visp_data.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;
using testing::slurp;

const std::string kSource = SAMFOV_SOURCE_DIR;
constexpr const char* kDocOut = "runs/visp/";  // the documented output folder

// Copied from calib/README.md; the test checks that both READMEs still show them verbatim.
const std::string kEyeInHand =
    "build/bin/samfov calib hand-eye --images datasets/third_party/visp-hand-eye/data-eye-in-hand "
    "--poses datasets/third_party/visp-hand-eye/data-eye-in-hand/samfov_poses.csv "
    "--target calib/targets/visp_chessboard_9x6.yaml "
    "--camera datasets/third_party/visp-hand-eye/data-eye-in-hand/samfov_camera.yaml "
    "--out runs/visp/eye_in_hand.yaml --report runs/visp/eye_in_hand";
const std::string kEyeToHand =
    "build/bin/samfov calib eye-to-hand --images "
    "datasets/third_party/visp-hand-eye/data-eye-to-hand "
    "--poses datasets/third_party/visp-hand-eye/data-eye-to-hand/samfov_poses.csv "
    "--target calib/targets/visp_tag36h11_48mm.yaml "
    "--camera datasets/third_party/visp-hand-eye/data-eye-to-hand/samfov_camera.yaml "
    "--out runs/visp/eye_to_hand.yaml --report runs/visp/eye_to_hand";

/// A markdown file's text with shell continuations ("\" + newline + indent) joined to one space.
std::string joinedDoc(const std::string& path) {
  const std::string text = slurp(path);
  return std::regex_replace(text, std::regex(R"( *\\\n *)"), " ");
}

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

struct CliRun {
  int exit_code = -1;
  std::string out, err, dir;
};

/// Runs `command` from the repository root with build/bin/samfov this build's binary and the
/// documented output folder a scratch folder (so the test never writes into the source tree).
CliRun runDocumented(const std::string& command, const std::string& name) {
  CliRun r;
  r.dir =
      (fs::temp_directory_path() / ("samfov_visp_cli_" + name + "_" + std::to_string(::getpid())))
          .string();
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  std::string cmd =
      replaceAll(command, "build/bin/samfov", std::string(SAMFOV_BINARY_DIR) + "/bin/samfov");
  cmd = replaceAll(cmd, kDocOut, r.dir + "/");
  const std::string shell =
      "cd '" + kSource + "' && " + cmd + " > " + r.dir + "/stdout.txt 2> " + r.dir + "/stderr.txt";
  const int status = std::system(shell.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(r.dir + "/stdout.txt");
  r.err = slurp(r.dir + "/stderr.txt");
  return r;
}

Eigen::Isometry3d vispPose(const Eigen::Vector3d& t, const Eigen::Vector3d& theta_u_deg) {
  return makePose(rotationFromThetaU(theta_u_deg * M_PI / 180.0), t);
}

double angleDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return rotationAngle(a.linear().transpose() * b.linear()) * 180.0 / M_PI;
}

TEST(CalibrationVispCli, TheDocumentedCommandsAreInBothReadmes) {
  for (const char* doc : {"/calib/README.md", "/README.md"}) {
    const std::string text = joinedDoc(kSource + doc);
    EXPECT_NE(text.find(kEyeInHand), std::string::npos) << doc << " lacks: " << kEyeInHand;
    EXPECT_NE(text.find(kEyeToHand), std::string::npos) << doc << " lacks: " << kEyeToHand;
  }
}

// The converter's quaternions against ViSP's theta-u read in C++ (core's rotationFromThetaU).
TEST(CalibrationVispCli, ConvertedPosesAreVispsPoses) {
  for (const char* folder : {"data-eye-in-hand", "data-eye-to-hand"}) {
    const std::string dir = test::kVispDir + "/" + folder;
    const std::vector<PosedImage> poses = readPosesCsv(dir + "/samfov_poses.csv");
    ASSERT_EQ(poses.size(), 8u) << folder;
    for (int i = 1; i <= 8; ++i) {
      const PosedImage& p = poses[i - 1];
      EXPECT_EQ(p.image, "franka_image-" + std::to_string(i) + ".png");
      const Eigen::Isometry3d visp =
          test::readVispPose(dir + "/franka_pose_rPe_" + std::to_string(i) + ".yaml");
      EXPECT_LT((p.T_B_H.translation() - visp.translation()).norm(), 1e-9) << folder << " " << i;
      EXPECT_LT(angleDeg(p.T_B_H, visp), 1e-6) << folder << " " << i;
    }
  }
}

/// The written camera file: the input intrinsics, the extrinsic key, mount_frame and the target's
/// pose (`target_key`).
CameraModel checkCameraFile(const std::string& out, const std::string& intrinsics,
                            const std::string& key, const std::string& mount,
                            const std::string& target_key) {
  const std::string text = slurp(out);
  EXPECT_NE(text.find(key + ": !!opencv-matrix"), std::string::npos) << text;
  EXPECT_NE(text.find(target_key + ": !!opencv-matrix"), std::string::npos) << text;
  EXPECT_NE(text.find("mount_frame: " + mount), std::string::npos) << text;
  const CameraModel cam = loadCameraCalibration(out);
  const CameraModel in = loadCameraCalibration(kSource + "/" + intrinsics);
  EXPECT_EQ(cam.mount_frame, mount);
  EXPECT_EQ(cam.width, 640);
  EXPECT_EQ(cam.height, 480);
  EXPECT_DOUBLE_EQ(cam.fx, in.fx);
  EXPECT_DOUBLE_EQ(cam.fy, in.fy);
  EXPECT_DOUBLE_EQ(cam.cx, in.cx);
  EXPECT_DOUBLE_EQ(cam.cy, in.cy);
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(cam.distortion[i], in.distortion[i]);
  return cam;
}

void expectReport(const std::string& dir) {
  for (const char* f : {"report.md", "per_view_errors.csv", "coverage.png", "residuals.png"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << dir << "/" << f;
}

TEST(CalibrationVispCli, HandEyeMatchesVispsPublishedEmc) {
  const CliRun r = runDocumented(kEyeInHand, "eye_in_hand");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("rms "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" over 8 views"), std::string::npos) << r.out;
  const CameraModel cam =
      checkCameraFile(r.dir + "/eye_in_hand.yaml",
                      "datasets/third_party/visp-hand-eye/data-eye-in-hand/samfov_camera.yaml",
                      "T_F_C", "lwr_flange", "T_B_T");
  expectReport(r.dir + "/eye_in_hand");
  // ViSP's e is the pose files' end effector, samfov's F: eMc = T_F_C.
  const Eigen::Isometry3d eMc = vispPose(Eigen::Vector3d(0.0577152, -0.0339249, -0.0422769),
                                         Eigen::Vector3d(0.1022, 0.5256, 90.6295));
  const double dt_mm = 1e3 * (cam.T_mount_C.translation() - eMc.translation()).norm();
  const double dr_deg = angleDeg(cam.T_mount_C, eMc);
  std::printf("hand-eye vs ViSP eMc: %.3f mm, %.4f deg\n", dt_mm, dr_deg);
  EXPECT_LT(dt_mm, 4.0);  // measured 1.26 mm, 0.13 deg
  EXPECT_LT(dr_deg, 0.5);
}

TEST(CalibrationVispCli, EyeToHandMatchesVispsPublishedRmc) {
  const CliRun r = runDocumented(kEyeToHand, "eye_to_hand");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find(" over 8 views"), std::string::npos) << r.out;
  const CameraModel cam =
      checkCameraFile(r.dir + "/eye_to_hand.yaml",
                      "datasets/third_party/visp-hand-eye/data-eye-to-hand/samfov_camera.yaml",
                      "T_B_C", "platform", "T_E_T");
  expectReport(r.dir + "/eye_to_hand");
  // The poses CSV holds ViSP's rPe (the end effector in the Franka's base r), so samfov's B is
  // r here and T_B_C is ViSP's rMc (on SAM, B is the platform: calib/README.md).
  const Eigen::Isometry3d rMc = vispPose(Eigen::Vector3d(0.954036, -0.0512357, 0.476220),
                                         Eigen::Vector3d(-63.2607, -63.7556, 73.8853));
  const double dt_mm = 1e3 * (cam.T_mount_C.translation() - rMc.translation()).norm();
  const double dr_deg = angleDeg(cam.T_mount_C, rMc);
  std::printf("eye-to-hand vs ViSP rMc: %.3f mm, %.4f deg\n", dt_mm, dr_deg);
  EXPECT_LT(dt_mm, 2.0);  // measured 0.47 mm, 0.33 deg
  EXPECT_LT(dr_deg, 1.0);
}

}  // namespace
}  // namespace samfov
