#include "samfov/calibration/robot_poses.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "samfov/core/csv.hpp"
#include "samfov/core/error.hpp"
#include "samfov/dataset/dataset_reader.hpp"
#include "samfov/dataset/joint_interpolation.hpp"
#include "samfov/model/kinematics.hpp"

namespace samfov {
namespace {

std::string baseName(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

}  // namespace

std::vector<PosedImage> readPosesCsv(const std::string& path) {
  const csv::Table table = csv::readFile(path);
  const std::size_t image_col = table.column("image");
  const char* names[7] = {"tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  std::size_t cols[7];
  for (int i = 0; i < 7; ++i) cols[i] = table.column(names[i]);
  if (table.rows.empty()) throw Error(path, "no pose rows (expected image,tx,ty,tz,qx,qy,qz,qw)");
  std::vector<PosedImage> poses;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    double v[7];
    for (int i = 0; i < 7; ++i) v[i] = table.number(r, cols[i]);
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    const double norm = q.norm();
    if (std::abs(norm - 1.0) > 1e-3) {
      throw Error(path + ": line " + std::to_string(table.line_numbers[r]),
                  "quaternion (qx,qy,qz,qw) has norm " + std::to_string(norm) + ", expected 1");
    }
    PosedImage p;
    p.image = table.rows[r][image_col];
    if (p.image.empty()) {
      throw Error(path + ": line " + std::to_string(table.line_numbers[r]),
                  "column 'image' is empty");
    }
    p.T_B_H.linear() = q.normalized().toRotationMatrix();
    p.T_B_H.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    poses.push_back(p);
  }
  return poses;
}

std::vector<PosedImage> matchPosesToImages(const std::vector<PosedImage>& poses,
                                           const std::vector<std::string>& image_files,
                                           const std::string& poses_file) {
  if (poses.size() != image_files.size()) {
    throw Error(poses_file, std::to_string(poses.size()) + " poses but " +
                                std::to_string(image_files.size()) +
                                " images; expected one pose per image");
  }
  std::map<std::string, Eigen::Isometry3d> by_name;
  for (const PosedImage& p : poses) {
    if (!by_name.emplace(baseName(p.image), p.T_B_H).second) {
      throw Error(poses_file, "image '" + p.image + "' appears twice");
    }
  }
  std::vector<PosedImage> out;
  for (const std::string& file : image_files) {
    const auto it = by_name.find(baseName(file));
    if (it == by_name.end()) {
      throw Error(poses_file, "no pose for image '" + baseName(file) + "'");
    }
    out.push_back({file, it->second});
  }
  return out;
}

std::vector<PosedImage> posesFromDataset(const std::string& dataset_dir, const std::string& camera,
                                         HandEyeSetup setup, const RobotModel& model) {
  namespace fs = std::filesystem;
  // The dataset module reads the layout; calibration wants every row of the camera and the
  // joints, so what the reader would skip is an error here (the images are checked when the
  // target is detected).
  dataset::DatasetLoadOptions load;
  load.cameras = {camera};
  load.check_image_files = false;
  const dataset::Dataset ds = dataset::loadDataset(dataset_dir, load);
  const std::string truth_dir = (fs::path(dataset_dir) / "groundtruth").string();
  for (const dataset::DatasetIssue& issue : ds.issues) {
    if (issue.reason == dataset::IssueReason::kMissingSensorYaml ||
        issue.reason == dataset::IssueReason::kInvalidSensorYaml ||
        issue.file.rfind(truth_dir, 0) == 0) {
      continue;
    }
    throw Error(issue.file + (issue.line > 0 ? ": line " + std::to_string(issue.line) : ""),
                std::string(dataset::toString(issue.reason)) + ": " + issue.detail);
  }
  const std::string joints_csv = (fs::path(dataset_dir) / "joints" / "data.csv").string();
  const std::string camera_csv = (fs::path(dataset_dir) / camera / "data.csv").string();
  if (ds.joints.size() < 2) throw Error(joints_csv, "expected at least 2 joint samples");
  const dataset::CameraStream& images = ds.cameras.front();
  if (images.frames.empty()) throw Error(camera_csv, "no images listed");
  RobotData data;
  std::vector<PosedImage> out;
  for (const dataset::Frame& frame : images.frames) {
    dataset::JointSample joints;
    if (dataset::interpolateJoints(ds.joints, frame.timestamp_ns, &joints, -1) !=
        dataset::JointLookup::kOk) {
      throw Error(camera_csv + ": line " + std::to_string(frame.line),
                  "image timestamp " + std::to_string(frame.timestamp_ns) +
                      " ns is outside the joint states' " +
                      std::to_string(ds.joints.front().timestamp_ns) + " .. " +
                      std::to_string(ds.joints.back().timestamp_ns) + " ns");
    }
    forwardKinematics(model, data, joints.q);
    PosedImage p;
    p.image = frame.path;
    if (setup == HandEyeSetup::kEyeInHand) {
      p.T_B_H = framePose(model, data, model.flange_frame);
    } else {
      p.T_B_H = framePose(model, data, model.platform_frame).inverse() *
                framePose(model, data, model.ee_frame);
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace samfov
