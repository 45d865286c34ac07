// `samfov model`: the JSON keys and values agree with the library at the requested state, the text
// report lists the tree, and bad input gives one error line and a non-zero exit.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace samfov {
namespace {

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

/// Runs the samfov binary with `args` (shell syntax) and captures stdout, stderr and the exit code.
RunResult runSamfov(const std::string& args) {
  static int counter = 0;  // with the pid: ctest runs each TEST as its own process, in parallel
  const std::string err_path = ::testing::TempDir() + "samfov_cli_model_" +
                               std::to_string(getpid()) + "_" + std::to_string(counter++) + ".err";
  const std::string command =
      std::string(SAMFOV_BINARY_DIR) + "/bin/samfov " + args + " 2>" + err_path;
  RunResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream err(err_path);
  std::stringstream text;
  text << err.rdbuf();
  result.err = text.str();
  std::remove(err_path.c_str());
  return result;
}

template <typename Matrix>
double maxDifference(const nlohmann::json& rows, const Matrix& expected) {
  EXPECT_EQ(rows.size(), static_cast<std::size_t>(expected.rows()));
  double worst = 0.0;
  for (int r = 0; r < expected.rows(); ++r) {
    EXPECT_EQ(rows[r].size(), static_cast<std::size_t>(expected.cols()));
    for (int c = 0; c < expected.cols(); ++c) {
      worst = std::max(worst, std::abs(rows[r][c].get<double>() - expected(r, c)));
    }
  }
  return worst;
}

double maxDifferenceVector(const nlohmann::json& values, const VectorN& expected) {
  EXPECT_EQ(values.size(), static_cast<std::size_t>(kDof));
  double worst = 0.0;
  for (int i = 0; i < kDof; ++i) {
    worst = std::max(worst, std::abs(values[i].get<double>() - expected[i]));
  }
  return worst;
}

void expectOneErrorLine(const RunResult& run, const std::string& mentions) {
  EXPECT_NE(run.exit_code, 0);
  EXPECT_FALSE(run.err.empty());
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find(mentions), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("internal error"), std::string::npos) << run.err;
}

const char* kQ = "0.3 0.2 -0.5 0.4 1.1 -0.7 0.6 0.25";
const char* kQd = "0.1 -0.4 0.3 0.2 -0.6 0.5 -0.3 0.8";

VectorN parse(const char* text) {
  std::istringstream in(text);
  VectorN v;
  for (int i = 0; i < kDof; ++i) in >> v[i];
  return v;
}

TEST(CliModelTest, JsonHasEveryKeyAndAgreesWithTheLibrary) {
  const RunResult run =
      runSamfov(std::string("model --json --q \"") + kQ + "\" --qd \"" + kQd + "\"");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // Exactly one JSON object on stdout.
  ASSERT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 1);
  const nlohmann::json j = nlohmann::json::parse(run.out);
  ASSERT_TRUE(j.is_object());
  for (const char* key : {"dof", "root_link", "ee_link", "joints", "total_mass", "q", "qd", "M",
                          "C", "g", "T_W_E", "J_E", "T_W_C0"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  const RobotModel model = loadUrdf(defaultUrdfPath());
  EXPECT_EQ(j["dof"].get<int>(), kDof);
  EXPECT_EQ(j["root_link"].get<std::string>(), "world");
  EXPECT_EQ(j["ee_link"].get<std::string>(), "tool_tip");
  ASSERT_EQ(j["joints"].size(), static_cast<std::size_t>(kDof));
  for (int i = 0; i < kDof; ++i) {
    const nlohmann::json& joint = j["joints"][i];
    const Body& body = model.bodies[i];
    EXPECT_EQ(joint["name"].get<std::string>(), body.joint_name);
    EXPECT_DOUBLE_EQ(joint["lower"].get<double>(), body.limits.lower);
    EXPECT_DOUBLE_EQ(joint["upper"].get<double>(), body.limits.upper);
    EXPECT_DOUBLE_EQ(joint["effort"].get<double>(), body.limits.effort);
    EXPECT_DOUBLE_EQ(joint["velocity"].get<double>(), body.limits.velocity);
  }
  EXPECT_NEAR(j["total_mass"].get<double>(), model.totalMass(), 1e-12);

  const VectorN q = parse(kQ), qd = parse(kQd);
  EXPECT_LT(maxDifferenceVector(j["q"], q), 1e-15);
  EXPECT_LT(maxDifferenceVector(j["qd"], qd), 1e-15);
  RobotData data;
  EXPECT_LT(maxDifference(j["M"], computeMassMatrix(model, data, q)), 1e-12);
  EXPECT_LT(maxDifferenceVector(j["g"], computeGravity(model, data, q)), 1e-12);
  EXPECT_LT(maxDifference(j["C"], computeCoriolisMatrix(model, data, q, qd)), 1e-12);
  forwardKinematics(model, data, q);
  EXPECT_LT(maxDifference(j["T_W_E"], framePose(model, data, model.ee_frame).matrix()), 1e-12);
  EXPECT_LT(maxDifference(j["T_W_C0"], framePose(model, data, model.cam0_frame).matrix()), 1e-12);
  Matrix6N J;
  frameBodyJacobian(model, data, model.ee_frame, J);
  EXPECT_LT(maxDifference(j["J_E"], J), 1e-12);
  // Row-major 4x4 homogeneous matrix.
  EXPECT_EQ(j["T_W_E"][3], nlohmann::json::array({0.0, 0.0, 0.0, 1.0}));
}

TEST(CliModelTest, DefaultStateIsZeroAndDegreesAreConverted) {
  const RunResult zero = runSamfov("model --json");
  ASSERT_EQ(zero.exit_code, 0) << zero.err;
  const nlohmann::json j0 = nlohmann::json::parse(zero.out);
  EXPECT_EQ(maxDifferenceVector(j0["q"], VectorN::Zero()), 0.0);
  const RunResult deg = runSamfov("model --json --deg --q \"90 0 0 0 0 0 0 -45\"");
  ASSERT_EQ(deg.exit_code, 0) << deg.err;
  const nlohmann::json j = nlohmann::json::parse(deg.out);
  EXPECT_NEAR(j["q"][0].get<double>(), M_PI / 2, 1e-15);
  EXPECT_NEAR(j["q"][7].get<double>(), -M_PI / 4, 1e-15);
  // Comma-separated values are accepted too.
  EXPECT_EQ(runSamfov("model --json --q 0,0,0,0,0,0,0,0").exit_code, 0);
}

// --hold-ee-yaw: the printed configuration has the requested yaw and the same tool-tip pose
// (checked through the library's forward kinematics, not the command's own output).
TEST(CliModelTest, HoldEeYawKeepsTheToolTip) {
  const char* start = "0 0 -16.2 0 68.3 0 84.5 0";
  const RunResult run =
      runSamfov(std::string("model --deg --q \"") + start + "\" --hold-ee-yaw 75 --q-only");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const RobotModel model = loadUrdf(defaultUrdfPath());
  RobotData data;
  forwardKinematics(model, data, parse(start) * (M_PI / 180));
  const Eigen::Isometry3d held = framePose(model, data, model.ee_frame);
  const VectorN q = parse(run.out.c_str()) * (M_PI / 180);
  EXPECT_NEAR(q[0], 75 * M_PI / 180, 1e-9);
  forwardKinematics(model, data, q);
  const Eigen::Isometry3d now = framePose(model, data, model.ee_frame);
  // --q-only prints 6 significant digits, so agreement is to ~1e-5 rad per joint.
  EXPECT_LT((now.translation() - held.translation()).norm(), 2e-5);
  EXPECT_LT(Eigen::AngleAxisd(now.linear().transpose() * held.linear()).angle(), 1e-4);
  const RunResult json =
      runSamfov(std::string("model --json --deg --q \"") + start + "\" --hold-ee-yaw 75");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_LT(j["hold_ee"]["position_error_m"].get<double>(), 1e-9);
  expectOneErrorLine(runSamfov(std::string("model --deg --q \"") + start + "\" --hold-ee-yaw 400"),
                     "--hold-ee-yaw");
}

TEST(CliModelTest, TextReportListsTheTree) {
  const RunResult run = runSamfov("model");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* word : {"base_yaw", "a1", "e1", "a6", "lwr_link_7", "total mass", "tool_tip",
                           "M =", "C =", "g =", "T_W_E", "J_E", "T_W_C0"}) {
    EXPECT_NE(run.out.find(word), std::string::npos) << word;
  }
}

// Every command that takes --q refuses one outside the URDF's limits (inclusive), hints at --deg
// when the numbers look like degrees, and warns instead with --allow-outside-limits.
TEST(CliModelTest, JointLimitsAreCheckedInEveryCommandWithQ) {
  const std::string out = ::testing::TempDir() + "samfov_cli_limits.png";
  const std::string beyond = "--q \"0 3 0 0 0 0 0 0\"";  // A1 limit: 2.96706 rad
  expectOneErrorLine(runSamfov("model " + beyond), "'a1' at 171.887 deg is outside");
  expectOneErrorLine(runSamfov("render --camera cam0 --out " + out + " " + beyond), "'a1'");
  expectOneErrorLine(runSamfov("fov " + beyond), "'a1'");
  expectOneErrorLine(runSamfov("detect " + out + " --camera " + std::string(SAMFOV_SOURCE_DIR) +
                               "/calib/cam0.yaml " + beyond),
                     "'a1'");
  expectOneErrorLine(runSamfov("model --q \"0 90 0 0 0 0 0 0\""), "look like degrees: add --deg");
  // At the limit exactly: accepted.
  EXPECT_EQ(runSamfov("model --json --q \"0 2.96706 0 0 0 0 0 0\"").exit_code, 0);
  const RunResult warned = runSamfov("model --json --allow-outside-limits " + beyond);
  EXPECT_EQ(warned.exit_code, 0) << warned.err;
  EXPECT_NE(warned.err.find("warning: --q: joint 1 'a1'"), std::string::npos) << warned.err;
}

// A camera file with intrinsics only (what `calib intrinsics` writes) is refused by every
// command that places the camera on the robot, naming the missing key; never an identity pose.
TEST(CliModelTest, IntrinsicsOnlyCameraFilesAreRefusedByName) {
  const std::string path = ::testing::TempDir() + "samfov_cli_intrinsics_only.yaml";
  std::ofstream(path) << "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 960\n"
                         "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                         "   data: [ 914., 0., 639.5, 0., 914., 479.5, 0., 0., 1. ]\n"
                         "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n"
                         "   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n";
  const std::string out = ::testing::TempDir() + "samfov_cli_intrinsics_only.png";
  const std::string q = " --deg --q \"0 0 -16.2 0 68.3 0 84.5 0\"";
  expectOneErrorLine(runSamfov("render --camera cam0 --calib " + path + " --out " + out + q),
                     "T_B_C: missing");
  expectOneErrorLine(runSamfov("render --camera cam1 --calib " + path + " --out " + out + q),
                     "T_F_C: missing");
  expectOneErrorLine(runSamfov("fov --calib " + path + q), "missing");
  expectOneErrorLine(runSamfov("detect " + out + " --camera " + path + q), "missing");
  std::remove(path.c_str());
}

TEST(CliModelTest, BadInputGivesOneErrorLine) {
  expectOneErrorLine(runSamfov("model --q \"1 2 3 4 5 6 7\""), "--q");
  expectOneErrorLine(runSamfov("model --q \"1 2 3 4 5 6 7 8 9\""), "--q");
  expectOneErrorLine(runSamfov("model --q \"0 0 0 x 0 0 0 0\""), "'x'");
  expectOneErrorLine(runSamfov("model --q \"0 0 0 0 0 0 0 nan\""), "nan");
  expectOneErrorLine(runSamfov("model --q \"0 0 0 0 0 0 0 inf\""), "inf");
  expectOneErrorLine(runSamfov("model --qd \"0 0 0 0 0 0 0 1e999\""), "--qd");
  expectOneErrorLine(runSamfov("model --q \"\" --qd \"1 2\""), "--qd");
  expectOneErrorLine(runSamfov("model --urdf missing.urdf"), "missing.urdf");
  // A URDF that does not load: the error names the file.
  const std::string path = ::testing::TempDir() + "samfov_cli_bad.urdf";
  {
    std::ofstream out(path);
    out << "<robot name=\"x\"><link name=\"a\"/></robot>";
  }
  expectOneErrorLine(runSamfov("model --urdf " + path), path);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace samfov
