#include "samfov/calibration/robot_poses.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "samfov/core/csv.hpp"
#include "samfov/core/error.hpp"
#include "samfov/model/kinematics.hpp"

namespace samfov {
namespace {

std::string baseName(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

std::int64_t timestampCell(const csv::Table& table, std::size_t row, std::size_t col) {
  const std::string& text = table.rows[row][col];
  try {
    std::size_t used = 0;
    const long long value = std::stoll(text, &used);
    if (used != text.size()) throw std::invalid_argument("trailing");
    return value;
  } catch (const std::exception&) {
    throw Error(table.file + ": line " + std::to_string(table.line_numbers[row]),
                "column '" + table.header[col] + "': expected an integer timestamp in ns, got '" +
                    text + "'");
  }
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
  const std::string camera_csv = (fs::path(dataset_dir) / camera / "data.csv").string();
  const std::string joints_csv = (fs::path(dataset_dir) / "joints" / "data.csv").string();
  const csv::Table images = csv::readFile(camera_csv);
  const csv::Table joints = csv::readFile(joints_csv);
  const std::size_t image_t = images.column("timestamp [ns]");
  const std::size_t image_file = images.column("filename");
  const std::size_t joint_t = joints.column("timestamp [ns]");
  std::size_t q_cols[kDof];
  for (int i = 0; i < kDof; ++i) q_cols[i] = joints.column("q" + std::to_string(i));
  if (joints.rows.size() < 2) throw Error(joints_csv, "expected at least 2 joint samples");
  if (images.rows.empty()) throw Error(camera_csv, "no images listed");

  std::vector<std::int64_t> t(joints.rows.size());
  std::vector<VectorN> q(joints.rows.size());
  for (std::size_t r = 0; r < joints.rows.size(); ++r) {
    t[r] = timestampCell(joints, r, joint_t);
    if (r > 0 && t[r] <= t[r - 1]) {
      throw Error(joints_csv + ": line " + std::to_string(joints.line_numbers[r]),
                  "timestamps must increase");
    }
    for (int i = 0; i < kDof; ++i) q[r][i] = joints.number(r, q_cols[i]);
  }
  RobotData data;
  std::vector<PosedImage> out;
  for (std::size_t r = 0; r < images.rows.size(); ++r) {
    const std::int64_t ti = timestampCell(images, r, image_t);
    if (ti < t.front() || ti > t.back()) {
      throw Error(camera_csv + ": line " + std::to_string(images.line_numbers[r]),
                  "image timestamp " + std::to_string(ti) + " ns is outside the joint states' " +
                      std::to_string(t.front()) + " .. " + std::to_string(t.back()) + " ns");
    }
    const std::size_t hi = static_cast<std::size_t>(
        std::max<std::ptrdiff_t>(1, std::lower_bound(t.begin(), t.end(), ti) - t.begin()));
    const double s = static_cast<double>(ti - t[hi - 1]) / static_cast<double>(t[hi] - t[hi - 1]);
    const VectorN qi = (1.0 - s) * q[hi - 1] + s * q[hi];
    forwardKinematics(model, data, qi);
    PosedImage p;
    p.image = (fs::path(dataset_dir) / camera / "data" / images.rows[r][image_file]).string();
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
