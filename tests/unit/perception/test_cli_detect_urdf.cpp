// samfov detect --urdf: the world-frame box and hole (--q) follow the robot file given, not the
// default one. Peer: the same image and q with a copy of the URDF whose suspension point is
// raised by a known height must give the same box and hole, raised by exactly that height.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <iterator>
#include <sstream>

#include "cli_run.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"
#include "synthetic_scene.hpp"

namespace {

using samfov::test::CliRun;

// stderr goes to a file named after the test: ctest runs the tests as parallel processes.
CliRun runDetect(const std::string& args) {
  return samfov::test::runSamfov(
      "detect " + args, std::string("perception_cli_urdf_") +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
}

/// The default URDF with the origin of joint `base_yaw` (world -> platform) raised by dz.
std::string raisedUrdf(double dz) {
  std::ifstream in(samfov::defaultUrdfPath());
  std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t joint = urdf.find("<joint name=\"base_yaw\"");
  EXPECT_NE(joint, std::string::npos);
  const std::string key = "<origin xyz=\"";
  const std::size_t origin = urdf.find(key, joint);
  EXPECT_NE(origin, std::string::npos);
  const std::size_t begin = origin + key.size();
  const std::size_t end = urdf.find('"', begin);
  std::istringstream xyz(urdf.substr(begin, end - begin));
  double x = 0.0, y = 0.0, z = 0.0;
  xyz >> x >> y >> z;
  EXPECT_FALSE(xyz.fail());
  std::ostringstream replacement;
  replacement.precision(17);
  replacement << x << " " << y << " " << z + dz;
  urdf.replace(begin, end - begin, replacement.str());
  const std::string path = std::string(SAMFOV_BINARY_DIR) + "/tests/perception_cli_raised.urdf";
  std::ofstream(path) << urdf;
  return path;
}

Eigen::Vector3d vec3(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

Eigen::Matrix4d mat4(const nlohmann::json& j) {
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T(r, c) = j[r][c].get<double>();
  }
  return T;
}

TEST(CliDetectUrdf, WorldFrameFollowsTheGivenRobotFile) {
  using namespace samfov;
  const Scene scene = loadScene(defaultScenePath());
  const double dz = 0.25;
  const std::string raised = raisedUrdf(dz);
  const std::string q = " --q \"10 0 -20 0 40 0 60 0\" --deg --json";
  for (const std::string camera : {"cam0", "cam1"}) {
    SCOPED_TRACE(camera);
    const std::string calib = std::string(SAMFOV_SOURCE_DIR) + "/calib/" + camera + ".yaml";
    const CameraModel cam = loadCameraCalibration(calib);
    const Eigen::Isometry3d T_C_O =
        test::cameraLookingAtBox(1.2, 55 * M_PI / 180, 200 * M_PI / 180);
    const std::string png =
        std::string(SAMFOV_BINARY_DIR) + "/tests/perception_cli_urdf_" + camera + ".png";
    saveGrayImagePng(png, test::renderBoxTop(cam, scene, T_C_O, {}, 2.0, 4));
    const std::string common = png + " --camera " + calib + " --scene " + defaultScenePath();

    const CliRun base = runDetect(common + q);
    const CliRun explicit_default = runDetect(common + " --urdf " + defaultUrdfPath() + q);
    const CliRun moved = runDetect(common + " --urdf " + raised + q);
    ASSERT_EQ(base.exit_code, 0) << base.stderr_text;
    ASSERT_EQ(explicit_default.exit_code, 0) << explicit_default.stderr_text;
    ASSERT_EQ(moved.exit_code, 0) << moved.stderr_text;
    ASSERT_EQ(base.lines.size(), 1u);
    ASSERT_EQ(explicit_default.lines.size(), 1u);
    ASSERT_EQ(moved.lines.size(), 1u);
    const auto& b = base.lines[0];
    const auto& m = moved.lines[0];
    ASSERT_TRUE(b["box"].contains("T_W_O"));
    ASSERT_TRUE(m["box"].contains("T_W_O"));
    ASSERT_EQ(b["hole"]["found"], true);
    ASSERT_EQ(m["hole"]["found"], true);

    // The default is models/sam.urdf.
    EXPECT_EQ(explicit_default.lines[0]["box"]["T_W_O"], b["box"]["T_W_O"]);

    // Same image, same camera-frame result; in W everything is raised by dz.
    const Eigen::Matrix4d T_b = mat4(b["box"]["T_W_O"]);
    const Eigen::Matrix4d T_m = mat4(m["box"]["T_W_O"]);
    EXPECT_LT((T_m.topLeftCorner<3, 3>() - T_b.topLeftCorner<3, 3>()).norm(), 1e-9);
    const Eigen::Vector3d shift = T_m.topRightCorner<3, 1>() - T_b.topRightCorner<3, 1>();
    EXPECT_LT((shift - Eigen::Vector3d(0.0, 0.0, dz)).norm(), 1e-9) << shift.transpose();
    const Eigen::Vector3d hole_shift = vec3(m["hole"]["center_W"]) - vec3(b["hole"]["center_W"]);
    EXPECT_LT((hole_shift - Eigen::Vector3d(0.0, 0.0, dz)).norm(), 1e-9);
    EXPECT_LT((vec3(m["hole"]["axis_W"]) - vec3(b["hole"]["axis_W"])).norm(), 1e-9);
  }
}

TEST(CliDetectUrdf, BadRobotFileOrMissingQIsAnError) {
  using namespace samfov;
  const std::string calib = std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml";
  const std::string png = std::string(SAMFOV_BINARY_DIR) + "/tests/perception_cli_urdf_blank.png";
  GrayImage blank;
  blank.width = 1280;
  blank.height = 960;
  blank.pixels.assign(static_cast<std::size_t>(blank.width) * blank.height, 128);
  saveGrayImagePng(png, blank);

  const std::string missing = std::string(SAMFOV_BINARY_DIR) + "/tests/no_such_robot.urdf";
  const CliRun r =
      runDetect(png + " --camera " + calib + " --urdf " + missing + " --q \"0 0 0 0 0 0 0 0\"");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(r.lines.empty());
  EXPECT_NE(r.stderr_text.find("no_such_robot.urdf"), std::string::npos) << r.stderr_text;

  // --urdf only serves the world frame of --q.
  const CliRun no_q = runDetect(png + " --camera " + calib + " --urdf " + defaultUrdfPath());
  EXPECT_NE(no_q.exit_code, 0);
  EXPECT_NE(no_q.stderr_text.find("--urdf"), std::string::npos) << no_q.stderr_text;
}

}  // namespace
