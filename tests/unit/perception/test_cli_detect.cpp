// samfov detect: JSON lines on real data, an error line per bad image with the others going on,
// non-zero exit when any failed, T_C_tag with a camera and tag size.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "cli_run.hpp"
#include "samfov/core/rotation.hpp"
#include "samfov/perception/camera_io.hpp"
#include "synthetic_scene.hpp"

namespace {

const std::string kData = std::string(SAMFOV_SOURCE_DIR) + "/datasets/third_party/";

using samfov::test::CliRun;

// stderr goes to a file named after the test: ctest runs the tests as parallel processes.
CliRun run(const std::string& args) {
  return samfov::test::runSamfov(
      "detect " + args,
      std::string("cli_detect_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
}

TEST(CliDetect, JsonLinesWithTagPosesAndErrorLines) {
  const std::string visp = kData + "visp-apriltag/AprilTag.png";
  const std::string calib = std::string(SAMFOV_BINARY_DIR) + "/tests/perception_cli_visp.yaml";
  std::ofstream(calib)
      << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
         "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
         "   data: [ 615.1674805, 0., 312.1889954, 0., 615.1675415, 243.4373779, 0., 0., 1. ]\n"
         "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
         "   data: [ 0., 0., 0., 0., 0. ]\n";
  const CliRun ok = run(visp + " --decimate 1 --camera " + calib + " --tag-size 0.053 --json");
  EXPECT_EQ(ok.exit_code, 0);
  ASSERT_EQ(ok.lines.size(), 1u);
  const auto& j = ok.lines[0];
  EXPECT_EQ(j["image"], visp);
  EXPECT_EQ(j["width"], 640);
  EXPECT_EQ(j["height"], 480);
  ASSERT_EQ(j["detections"].size(), 12u);
  for (const auto& d : j["detections"]) {
    EXPECT_EQ(d["corners"].size(), 4u);
    EXPECT_EQ(d["corners"][0].size(), 2u);
    EXPECT_TRUE(d.contains("hamming"));
    EXPECT_TRUE(d.contains("decision_margin"));
    ASSERT_TRUE(d.contains("T_C_tag"));
    EXPECT_NEAR(d["T_C_tag"][3][3].get<double>(), 1.0, 1e-12);
    EXPECT_GT(d["T_C_tag"][2][3].get<double>(), 0.3);  // tags are ~0.5 m away
  }
  // id 8's first corner: ViSP's ground truth (v u, libapriltag convention) is 51.611 245.347.
  EXPECT_EQ(j["detections"][0]["id"], 8);
  EXPECT_NEAR(j["detections"][0]["corners"][0][0].get<double>(), 245.347 - 0.5, 0.05);
  EXPECT_NEAR(j["detections"][0]["corners"][0][1].get<double>(), 51.611 - 0.5, 0.05);

  const std::string truncated =
      std::string(SAMFOV_BINARY_DIR) + "/tests/perception_cli_truncated.png";
  {
    std::ifstream in(visp, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const CliRun mixed = run("/no/such/image.png " + truncated + " " + visp + " --json");
  EXPECT_EQ(mixed.exit_code, 1);
  ASSERT_EQ(mixed.lines.size(), 3u);
  EXPECT_TRUE(mixed.lines[0].contains("error"));
  EXPECT_TRUE(mixed.lines[1].contains("error"));
  EXPECT_NE(mixed.lines[1]["error"].get<std::string>().find("truncated"), std::string::npos);
  EXPECT_FALSE(mixed.lines[2].contains("error"));
  EXPECT_GT(mixed.lines[2]["detections"].size(), 0u);

  EXPECT_EQ(run(visp + " --family tag99h99 --json").exit_code, 1);
  EXPECT_EQ(run(visp + " --decimate 0 --json").exit_code, 1);
  EXPECT_EQ(run(visp + " --tag-size 0.05 --json").exit_code, 1);  // needs --camera
  EXPECT_EQ(run(visp + " --refine-edges sometimes --json").exit_code, 1);
  EXPECT_EQ(run(visp + " --refine-corners maybe --json").exit_code, 1);
  // --refine-corners on: the sub-pixel line fit moves id 8's corner off libapriltag's raw one,
  // but by far less than a pixel (on renders it halves the error to the true projection).
  const CliRun refined = run(visp + " --decimate 1 --refine-corners on --json");
  ASSERT_EQ(refined.exit_code, 0);
  ASSERT_EQ(refined.lines.size(), 1u);
  const auto& d8 = refined.lines[0]["detections"][0];
  ASSERT_EQ(d8["id"], 8);
  const double du = d8["corners"][0][0].get<double>() - (245.347 - 0.5);
  const double dv = d8["corners"][0][1].get<double>() - (51.611 - 0.5);
  EXPECT_GT(std::hypot(du, dv), 1e-3) << "refinement changed nothing";
  EXPECT_LT(std::hypot(du, dv), 0.5);
  // A camera of another size than the image: an error line, not a wrong pose.
  const CliRun mismatch = run(visp + " --camera " + std::string(SAMFOV_SOURCE_DIR) +
                              "/calib/cam0.yaml --tag-size 0.05 --json");
  EXPECT_EQ(mismatch.exit_code, 1);
  ASSERT_EQ(mismatch.lines.size(), 1u);
  EXPECT_TRUE(mismatch.lines[0].contains("error"));
}

TEST(CliDetect, SceneGivesBoxPoseAndHole) {
  using namespace samfov;
  const CameraModel cam =
      loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
  const Scene scene = loadScene(defaultScenePath());
  const Eigen::Isometry3d T_C_O = test::cameraLookingAtBox(1.2, 55 * M_PI / 180, 200 * M_PI / 180);
  const std::string png = std::string(SAMFOV_BINARY_DIR) + "/tests/perception_cli_box.png";
  saveGrayImagePng(png, test::renderBoxTop(cam, scene, T_C_O, {}, 2.0, 4));
  const CliRun r =
      run(png + " --camera " + std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml --scene " +
          defaultScenePath() + " --q \"0 0 -16.2 0 68.3 0 84.5 0\" --deg --json");
  EXPECT_EQ(r.exit_code, 0);
  ASSERT_EQ(r.lines.size(), 1u);
  const auto& j = r.lines[0];
  EXPECT_EQ(j["detections"].size(), 4u);
  ASSERT_EQ(j["box"]["status"], "ok");
  Eigen::Matrix4d T;
  for (int a = 0; a < 4; ++a) {
    for (int b = 0; b < 4; ++b) T(a, b) = j["box"]["T_C_O"][a][b].get<double>();
  }
  EXPECT_LT((T.topRightCorner<3, 1>() - T_C_O.translation()).norm(), 0.002);
  EXPECT_LT(j["box"]["rms"].get<double>(), 0.5);
  EXPECT_TRUE(j["box"].contains("T_W_O"));
  ASSERT_EQ(j["hole"]["found"], true);
  EXPECT_EQ(j["hole"]["method"], "predicted_roi");
  const Eigen::Vector3d c(j["hole"]["center"][0].get<double>(),
                          j["hole"]["center"][1].get<double>(),
                          j["hole"]["center"][2].get<double>());
  EXPECT_LT((c - (T_C_O * scene.T_O_H()).translation()).norm(), 0.003);
  EXPECT_TRUE(j["hole"].contains("center_W"));
  EXPECT_TRUE(j["hole"].contains("ellipse"));
  EXPECT_EQ(j["hole"]["status"], "found");
  EXPECT_FALSE(j["hole"].contains("reason"));
  EXPECT_GT(j["hole"]["rim_seen_fraction"].get<double>(), 0.9);
  EXPECT_GT(j["hole"]["center_tolerance_px"].get<double>(), 0.0);
}

// The hole hidden (an arm's grey over it), the tags seen: "occluded" with the reason, no hole.
TEST(CliDetect, HiddenHoleIsReportedOccluded) {
  using namespace samfov;
  const CameraModel cam =
      loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
  const Scene scene = loadScene(defaultScenePath());
  const Eigen::Isometry3d T_C_O = test::cameraLookingAtBox(1.2, 55 * M_PI / 180, 200 * M_PI / 180);
  test::ImageOccluder arm;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(-0.04, -0.04), Eigen::Vector2d(0.04, -0.04),
                                   Eigen::Vector2d(0.04, 0.04), Eigen::Vector2d(-0.04, 0.04)}) {
    Eigen::Vector2d uv;
    project(cam, T_C_O * Eigen::Vector3d(p.x(), p.y(), 0.0), &uv);
    arm.polygon.push_back(uv);
  }
  const std::string png = std::string(SAMFOV_BINARY_DIR) + "/tests/perception_cli_hidden_hole.png";
  saveGrayImagePng(png, test::renderBoxTop(cam, scene, T_C_O, {arm}, 2.0, 4));
  const CliRun r = run(png + " --camera " + std::string(SAMFOV_SOURCE_DIR) +
                       "/calib/cam0.yaml --scene " + defaultScenePath() + " --json");
  EXPECT_EQ(r.exit_code, 0);
  ASSERT_EQ(r.lines.size(), 1u);
  const auto& h = r.lines[0]["hole"];
  EXPECT_EQ(r.lines[0]["box"]["status"], "ok");
  EXPECT_EQ(h["found"], false);
  EXPECT_EQ(h["status"], "occluded");
  EXPECT_EQ(h["method"], "predicted_roi");
  ASSERT_TRUE(h.contains("reason"));
  EXPECT_NE(h["reason"].get<std::string>().find("not seen"), std::string::npos) << h.dump();
  EXPECT_LT(h["rim_seen_fraction"].get<double>(), 0.5);
  EXPECT_FALSE(h.contains("center"));
}

// Real photos nobody here made (NASA Swarmathon, tag36h11 id 0 on rovers): a tag 0 gives the
// scene's box a pose, but there is no box, and no hole must be reported. Before the consistency
// rules the direct search reported one on every photo (blobs at 0.7-1.7 m).
TEST(CliDetect, NoHoleOnPhotosWithoutTheBox) {
  using namespace samfov;
  const std::string calib =
      std::string(SAMFOV_BINARY_DIR) + "/tests/perception_cli_swarmathon.yaml";
  std::ofstream(calib) << "%YAML:1.0\n---\nimage_width: 799\nimage_height: 533\n"
                          "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                          "   data: [ 700., 0., 399., 0., 700., 266., 0., 0., 1. ]\n"
                          "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n"
                          "   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n";
  const std::string dir = kData + "apriltag-swarmathon/";
  const CliRun r =
      run(dir + "33369213973_9d9bb4cc96_c.jpg " + dir + "34085369442_304b6bafd9_c.jpg " + dir +
          "34139872896_defdb2f8d9_c.jpg --camera " + calib + " --scene " + defaultScenePath() +
          " --json");
  EXPECT_EQ(r.exit_code, 0);
  ASSERT_EQ(r.lines.size(), 3u);
  for (const auto& j : r.lines) {
    EXPECT_EQ(j["hole"]["found"], false) << j["image"] << " " << j["hole"].dump();
    EXPECT_NE(j["hole"]["status"], "found");
    EXPECT_TRUE(j["hole"].contains("reason"));
  }
}

}  // namespace
