// AprilTag detection and tag poses against other projects' published ground truth
// (datasets/third_party, see their README.md).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <vector>

#include <Eigen/Eigenvalues>

#include "samfov/core/rotation.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/image_io.hpp"
#include "samfov/perception/tag_pose.hpp"

namespace samfov {
namespace {

const std::string kData = std::string(SAMFOV_SOURCE_DIR) + "/datasets/third_party/";

using Corners = std::array<Eigen::Vector2d, 4>;

Corners toLibApriltagConvention(const Corners& c) {
  Corners out;
  for (int k = 0; k < 4; ++k) out[k] = c[k] + Eigen::Vector2d::Constant(kLibApriltagPixelOffset);
  return out;
}

double maxCornerDistance(const Corners& a, const Corners& b) {
  double d = 0.0;
  for (int k = 0; k < 4; ++k) d = std::max(d, (a[k] - b[k]).norm());
  return d;
}

TEST(AprilTagRealData, SwarmathonAll47DetectionsMatchWithinPoint2Px) {
  const char* names[] = {"33369213973_9d9bb4cc96_c", "34085369442_304b6bafd9_c",
                         "34139872896_defdb2f8d9_c"};
  AprilTagParams params;
  params.decimate = 1.0;
  params.refine_edges = false;
  params.refine_corners = false;  // the expected corners are libapriltag's raw output
  AprilTagDetector detector(params);
  int total_expected = 0, total_matched = 0;
  double worst = 0.0;
  for (const char* name : names) {
    const std::string base = kData + "apriltag-swarmathon/" + name;
    std::vector<Corners> expected;
    std::ifstream file(base + ".txt");
    ASSERT_TRUE(file) << base;
    std::string line;
    while (std::getline(file, line)) {
      if (line.empty()) continue;
      for (char& ch : line) {
        if (ch == ',' || ch == '(' || ch == ')') ch = ' ';
      }
      std::istringstream in(line);
      int id = -1;
      Corners c;
      in >> id;
      for (auto& p : c) in >> p.x() >> p.y();
      ASSERT_TRUE(in) << line;
      EXPECT_EQ(id, 0);
      expected.push_back(c);
    }
    const GrayImage image = loadGrayImage(base + ".jpg");
    const auto detections = detector.detect(image.view());
    EXPECT_EQ(detections.size(), expected.size()) << name;
    std::vector<bool> used(detections.size(), false);
    for (const Corners& e : expected) {
      double best = 1e9;
      int best_index = -1;
      for (std::size_t i = 0; i < detections.size(); ++i) {
        if (used[i] || detections[i].id != 0) continue;
        const double d = maxCornerDistance(toLibApriltagConvention(detections[i].corners), e);
        if (d < best) {
          best = d;
          best_index = static_cast<int>(i);
        }
      }
      ++total_expected;
      if (best_index >= 0 && best < 0.2) {
        used[best_index] = true;
        ++total_matched;
      }
      if (best_index >= 0) worst = std::max(worst, best);
      EXPECT_LT(best, 0.2) << name;
    }
  }
  EXPECT_EQ(total_expected, 47);
  EXPECT_EQ(total_matched, 47);
  std::printf("[swarmathon] %d/%d detections matched, worst corner deviation %.4f px\n",
              total_matched, total_expected, worst);
}

struct VispTag {
  int id;
  Corners corners_lib;  // libapriltag convention, (u, v)
  Eigen::Isometry3d T_C_visp;
};

std::map<int, VispTag> loadVispGroundTruth() {
  std::map<int, VispTag> tags;
  std::ifstream det(kData + "visp-apriltag/ground_truth_detection.txt");
  std::string header;
  while (det >> header) {
    const int id = std::stoi(header.substr(header.rfind('_') + 1));
    VispTag& tag = tags[id];
    tag.id = id;
    for (auto& p : tag.corners_lib) det >> p.y() >> p.x();  // row first: v u
  }
  std::ifstream pose(kData + "visp-apriltag/ground_truth_pose.txt");
  while (pose >> header) {
    const int id = std::stoi(header.substr(header.rfind('_') + 1));
    Eigen::Vector3d t, tu;
    pose >> t.x() >> t.y() >> t.z() >> tu.x() >> tu.y() >> tu.z();
    tags[id].T_C_visp = makePose(rotationFromThetaU(tu), t);
  }
  return tags;
}

TEST(AprilTagRealData, VispTwelveTagsCornersAndPoses) {
  const auto truth = loadVispGroundTruth();
  ASSERT_EQ(truth.size(), 12u);
  CameraModel cam;
  cam.width = 640;
  cam.height = 480;
  cam.fx = 615.1674805;
  cam.fy = 615.1675415;
  cam.cx = 312.1889954;
  cam.cy = 243.4373779;
  const double size = 0.053;
  const GrayImage image = loadGrayImage(kData + "visp-apriltag/AprilTag.png");
  // ViSP's corners and poses come from its own libapriltag detection: the raw corners must
  // match them; the refined corners are reported against them too.
  double raw_normal_rms = 0.0;
  for (const bool refine_corners : {false, true}) {
    AprilTagParams params;
    params.decimate = 1.0;
    params.refine_corners = refine_corners;
    AprilTagDetector detector(params);
    const auto detections = detector.detect(image.view());
    EXPECT_EQ(detections.size(), 12u);
    double worst_corner = 0.0, worst_t = 0.0, worst_r = 0.0, worst_t_lib = 0.0, worst_r_lib = 0.0;
    double corner_sum2 = 0.0;
    int found = 0;
    // The 12 tags are printed on one flat sheet: the spread of their normals and the distance of
    // their centres from a common plane measure the per-tag pose noise without ViSP's poses.
    std::vector<Eigen::Vector3d> normals, centres;
    for (const TagDetection& d : detections) {
      const auto it = truth.find(d.id);
      ASSERT_NE(it, truth.end()) << d.id;
      ++found;
      const double corner_error =
          maxCornerDistance(toLibApriltagConvention(d.corners), it->second.corners_lib);
      worst_corner = std::max(worst_corner, corner_error);
      const Corners lib_convention = toLibApriltagConvention(d.corners);
      for (int k = 0; k < 4; ++k) {
        corner_sum2 += (lib_convention[k] - it->second.corners_lib[k]).squaredNorm();
      }
      EXPECT_LT(corner_error, 0.5) << d.id;
      const TagPose pose = estimateTagPoseIppe(cam, d.corners, size);
      ASSERT_TRUE(pose.valid);
      const Eigen::Isometry3d T_C_visp = vispTagFrameFromApriltag(pose.T_C_tag);
      const double t_err = (T_C_visp.translation() - it->second.T_C_visp.translation()).norm();
      const double r_err =
          rotationAngle(T_C_visp.linear().transpose() * it->second.T_C_visp.linear());
      // ViSP's poses come from libapriltag's raw corners: the raw path must reproduce them;
      // the refined corners' poses differ from them by the refinement's own shift.
      EXPECT_LT(t_err, 0.005) << d.id;
      EXPECT_LT(r_err, (refine_corners ? 0.5 : 0.3) * M_PI / 180.0) << d.id;
      worst_t = std::max(worst_t, t_err);
      worst_r = std::max(worst_r, r_err);
      normals.push_back(pose.T_C_tag.linear().col(2));
      centres.push_back(pose.T_C_tag.translation());
      const TagPose lib = estimateTagPoseApriltag(cam, d, size);
      const Eigen::Isometry3d T_lib = vispTagFrameFromApriltag(lib.T_C_tag);
      worst_t_lib =
          std::max(worst_t_lib, (T_lib.translation() - it->second.T_C_visp.translation()).norm());
      worst_r_lib = std::max(
          worst_r_lib, rotationAngle(T_lib.linear().transpose() * it->second.T_C_visp.linear()));
    }
    EXPECT_EQ(found, 12);
    Eigen::Vector3d mean_normal = Eigen::Vector3d::Zero(), mean_centre = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < normals.size(); ++i) {
      mean_normal += normals[i];
      mean_centre += centres[i];
    }
    mean_normal.normalize();
    mean_centre /= std::max<std::size_t>(1, centres.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    double normal_sum2 = 0.0;
    for (std::size_t i = 0; i < normals.size(); ++i) {
      const double a = std::acos(std::min(1.0, normals[i].dot(mean_normal)));
      normal_sum2 += a * a;
      scatter += (centres[i] - mean_centre) * (centres[i] - mean_centre).transpose();
    }
    const double normal_rms = std::sqrt(normal_sum2 / std::max<std::size_t>(1, normals.size()));
    const double plane_rms =
        std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues()(0) /
                  std::max<std::size_t>(1, centres.size()));
    std::printf(
        "[visp-apriltag] refine_corners %s: sheet flatness from the 12 IPPE poses: normals "
        "%.3f deg rms from their mean, centres %.3f mm rms from their plane\n",
        refine_corners ? "on " : "off", normal_rms * 180 / M_PI, 1e3 * plane_rms);
    // The refinement must not make the sheet less flat than the raw corners do.
    if (refine_corners) {
      EXPECT_LT(normal_rms, 1.1 * raw_normal_rms);
    } else {
      raw_normal_rms = normal_rms;
    }
    std::printf(
        "[visp-apriltag] refine_corners %s: %d/12 found, worst corner %.4f px (rms %.4f); IPPE "
        "worst %.3f mm %.4f deg; estimate_tag_pose worst %.3f mm %.4f deg\n",
        refine_corners ? "on " : "off", found, worst_corner,
        std::sqrt(corner_sum2 / std::max(1, 4 * found)), 1e3 * worst_t, worst_r * 180 / M_PI,
        1e3 * worst_t_lib, worst_r_lib * 180 / M_PI);
    EXPECT_LT(worst_t_lib, 0.005);
  }
}

TEST(AprilTagRealData, VispBenchmarkPosesAgainstTrueCmo) {
  CameraModel cam;
  cam.width = 640;
  cam.height = 480;
  cam.fx = cam.fy = 700.0;
  cam.cx = 320.0;
  cam.cy = 240.0;
  const std::string dir = kData + "visp-apriltag-benchmark-640x480/";
  const GrayImage image = loadGrayImage(dir + "tag36_11_640x480.png");
  for (const bool refine_corners : {false, true}) {
    AprilTagParams params;
    params.decimate = 1.0;
    params.refine_corners = refine_corners;
    AprilTagDetector detector(params);
    const auto detections = detector.detect(image.view());
    EXPECT_EQ(detections.size(), 5u);
    int checked = 0;
    double sum_t = 0.0, sum_r = 0.0, sum_t_lib = 0.0, sum_r_lib = 0.0;
    Eigen::Vector2d mean_offset = Eigen::Vector2d::Zero();
    for (const TagDetection& d : detections) {
      ASSERT_GE(d.id, 0);
      ASSERT_LE(d.id, 4);
      std::ifstream file(dir + "cMo_" + std::to_string(d.id) + ".txt");
      Eigen::Matrix4d M;
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) file >> M(r, c);
      }
      ASSERT_TRUE(file);
      Eigen::Isometry3d T_C_visp_true = Eigen::Isometry3d::Identity();
      T_C_visp_true.linear() = M.topLeftCorner<3, 3>();
      T_C_visp_true.translation() = M.topRightCorner<3, 1>();
      const double size = d.id <= 2 ? 0.20 : 0.10;
      // The TRUE corners match the detection only in AprilTag's frame (ViSP's flipped back).
      const Eigen::Isometry3d T_C_tag_true = vispTagFrameFromApriltag(T_C_visp_true);
      const double true_rms = tagReprojectionRms(cam, d.corners, size, T_C_tag_true);
      const double unflipped_rms = tagReprojectionRms(cam, d.corners, size, T_C_visp_true);
      EXPECT_LT(true_rms, 1.5) << d.id;
      EXPECT_GT(unflipped_rms, 5.0) << d.id;
      // Mean offset of the detected corners from the true projection (a convention check).
      Eigen::Vector2d offset = Eigen::Vector2d::Zero();
      const auto true_corners = tagCornersInTag(size);
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector2d uv;
        EXPECT_TRUE(project(cam, T_C_tag_true * true_corners[k], &uv));
        offset += (d.corners[k] - uv) / 4.0;
      }
      mean_offset += offset / 5.0;
      const TagPose pose = estimateTagPoseIppe(cam, d.corners, size);
      ASSERT_TRUE(pose.valid);
      const double t_err = (pose.T_C_tag.translation() - T_C_tag_true.translation()).norm();
      const double r_err = rotationAngle(pose.T_C_tag.linear().transpose() * T_C_tag_true.linear());
      const TagPose lib = estimateTagPoseApriltag(cam, d, size);
      const double t_lib = (lib.T_C_tag.translation() - T_C_tag_true.translation()).norm();
      const double r_lib = rotationAngle(lib.T_C_tag.linear().transpose() * T_C_tag_true.linear());
      std::printf(
          "[visp-benchmark] refine_corners %s id %d range %.3f m: IPPE %.2f mm %.3f deg (rms %.3f "
          "px), "
          "estimate_tag_pose %.2f mm %.3f deg; true-pose corner rms %.3f px, mean offset (%.3f, "
          "%.3f) px\n",
          refine_corners ? "on " : "off", d.id, T_C_tag_true.translation().norm(), 1e3 * t_err,
          r_err * 180 / M_PI, pose.reprojection_rms_px, 1e3 * t_lib, r_lib * 180 / M_PI, true_rms,
          offset.x(), offset.y());
      // Published figures for estimate_tag_pose: 1.5..20.8 mm, 0.11..0.33 deg at 1.6..3.0 m.
      EXPECT_LT(t_err, 0.03) << d.id;
      EXPECT_LT(r_err, 1.0 * M_PI / 180.0) << d.id;
      sum_t += t_err;
      sum_r += r_err;
      sum_t_lib += t_lib;
      sum_r_lib += r_lib;
      ++checked;
    }
    EXPECT_EQ(checked, 5);
    std::printf(
        "[visp-benchmark] refine_corners %s: mean IPPE %.2f mm %.3f deg, estimate_tag_pose %.2f mm "
        "%.3f deg; corners minus true projection, mean (%.3f, %.3f) px\n",
        refine_corners ? "on " : "off", 1e3 * sum_t / std::max(1, checked),
        sum_r / std::max(1, checked) * 180 / M_PI, 1e3 * sum_t_lib / std::max(1, checked),
        sum_r_lib / std::max(1, checked) * 180 / M_PI, mean_offset.x(), mean_offset.y());
  }
}

TEST(AprilTagRealData, RefinedCornersStayNearTheRawOnesOrFallBack) {
  // Real photos (blur, JPEG, tiny and edge-on tags): the refinement moves a corner by about the
  // raw corners' own error or not at all; tags with bits under min_bit_px keep the raw corners.
  const std::vector<std::string> photos = {
      kData + "visp-apriltag/AprilTag.png",
      kData + "apriltag-swarmathon/33369213973_9d9bb4cc96_c.jpg",
      kData + "apriltag-swarmathon/34085369442_304b6bafd9_c.jpg",
      kData + "apriltag-swarmathon/34139872896_defdb2f8d9_c.jpg"};
  for (const std::string& path : photos) {
    const GrayImage image = loadGrayImage(path);
    AprilTagParams params;
    params.decimate = 1.0;
    params.refine_corners = false;
    const auto raw = AprilTagDetector(params).detect(image.view());
    params.refine_corners = true;
    const auto refined = AprilTagDetector(params).detect(image.view());
    ASSERT_EQ(raw.size(), refined.size()) << path;
    ASSERT_FALSE(raw.empty()) << path;
    int n_refined = 0;
    double worst = 0.0, sum2 = 0.0;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      EXPECT_FALSE(raw[i].corners_refined);
      n_refined += refined[i].corners_refined;
      for (int k = 0; k < 4; ++k) {
        const double shift = (refined[i].corners[k] - raw[i].corners[k]).norm();
        if (!refined[i].corners_refined) {
          EXPECT_EQ(shift, 0.0);
        }
        worst = std::max(worst, shift);
        sum2 += shift * shift;
        EXPECT_LT(shift, 0.5) << path << " tag " << i << " corner " << k;
      }
    }
    std::printf(
        "[refine real] %s: %d/%zu tags refined, corner shift from raw rms %.3f px, worst "
        "%.3f px\n",
        path.substr(path.rfind('/') + 1).c_str(), n_refined, raw.size(),
        std::sqrt(sum2 / (4.0 * raw.size())), worst);
  }
}

}  // namespace
}  // namespace samfov
