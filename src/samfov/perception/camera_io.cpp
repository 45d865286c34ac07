#include "samfov/perception/camera_io.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include <opencv2/core.hpp>

#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov {
namespace {

// OpenCV's FileStorage keeps both entries of a repeated key and fs[key] returns one of them, so
// a duplicate would silently drop a value: refuse it, as yaml::loadFile does for samfov's YAML.
void refuseDuplicateKeys(const cv::FileNode& node, const std::string& path,
                         const std::string& prefix, int depth = 0) {
  if (depth > 50) throw Error(path, prefix + ": nested too deeply");
  if (!node.isMap()) return;
  std::set<std::string> seen;
  for (cv::FileNodeIterator it = node.begin(); it != node.end(); ++it) {
    const cv::FileNode child = *it;
    const std::string key = child.name();
    const std::string field = prefix.empty() ? key : prefix + "." + key;
    if (!seen.insert(key).second) throw Error(path, field + ": duplicate key");
    // An !!opencv-matrix is a map of rows, cols, dt, data; the check covers it as well.
    refuseDuplicateKeys(child, path, field, depth + 1);
  }
}

cv::Mat readMatrix(const cv::FileStorage& fs, const std::string& path, const std::string& key,
                   int rows, int cols, bool allow_transposed = false) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) throw Error(path, key + ": missing");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    throw Error(path, key + ": expected an !!opencv-matrix");
  }
  if (m.empty()) throw Error(path, key + ": expected an !!opencv-matrix");
  if (allow_transposed && m.rows == cols && m.cols == rows) m = m.t();
  if (m.rows != rows || m.cols != cols) {
    throw Error(path, key + ": expected a " + std::to_string(rows) + "x" + std::to_string(cols) +
                          " matrix, got " + std::to_string(m.rows) + "x" + std::to_string(m.cols));
  }
  cv::Mat out;
  m.convertTo(out, CV_64F);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (!std::isfinite(out.at<double>(r, c))) throw Error(path, key + ": non-finite entry");
    }
  }
  return out;
}

// The largest image side a camera file may give (px): larger sizes are typos, and would have
// the renderer and the detectors allocate gigabytes.
constexpr int kMaxImageSide = 32768;

int readImageSide(const cv::FileStorage& fs, const std::string& path, const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) throw Error(path, key + ": missing");
  const std::string expected = "expected an integer in 1.." + std::to_string(kMaxImageSide);
  if (!node.isInt()) throw Error(path, key + ": " + expected);
  const int value = static_cast<int>(node);
  if (value <= 0 || value > kMaxImageSide) {
    throw Error(path, key + ": " + expected + ", got " + std::to_string(value));
  }
  return value;
}

Eigen::Isometry3d poseFromMatrix(const Eigen::Matrix4d& T, const std::string& where) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0.0) {
    throw Error(where, "expected a rigid transform (orthonormal rotation, det +1)");
  }
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    throw Error(where, "expected the last row [0 0 0 1]");
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // Re-orthonormalise so that files written with few digits give an exact rotation.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  pose.linear() = svd.matrixU() * svd.matrixV().transpose();
  pose.translation() = T.topRightCorner<3, 1>();
  return pose;
}

void validateIntrinsics(const CameraModel& cam, const std::string& path) {
  if (!(cam.fx > 0.0) || !(cam.fy > 0.0)) {
    throw Error(path, "camera_matrix: expected fx > 0 and fy > 0");
  }
}

// The deepest flow nesting ([ and {) a camera file may have. OpenCV's YAML parser recurses once
// per level and overflows the stack (SIGSEGV) on a hundred thousand; a camera file needs two.
constexpr int kMaxFlowDepth = 64;

// The deepest nesting of [ and { in `path`, outside quotes and comments; stops past `limit`.
int flowNestingDepth(const std::string& path, int limit) {
  std::ifstream in(path, std::ios::binary);
  int depth = 0, deepest = 0;
  char quote = 0;
  bool comment = false;
  for (char c; deepest <= limit && in.get(c);) {
    if (comment) {
      comment = c != '\n';
    } else if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      comment = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

CameraModel readCameraFile(const cv::FileStorage& fs, const std::string& path) {
  if (!fs.root().isMap()) {
    throw Error(path, "expected a map of keys (image_width, image_height, camera_matrix, ...)");
  }
  refuseDuplicateKeys(fs.root(), path, "");
  CameraModel cam;
  const cv::FileNode name = fs["camera_name"];
  if (!name.empty() && name.isString()) cam.name = static_cast<std::string>(name);
  cam.width = readImageSide(fs, path, "image_width");
  cam.height = readImageSide(fs, path, "image_height");
  const cv::Mat K = readMatrix(fs, path, "camera_matrix", 3, 3);
  if (std::abs(K.at<double>(0, 1)) > 1e-12 || std::abs(K.at<double>(1, 0)) > 1e-12 ||
      std::abs(K.at<double>(2, 0)) > 1e-12 || std::abs(K.at<double>(2, 1)) > 1e-12 ||
      std::abs(K.at<double>(2, 2) - 1.0) > 1e-12) {
    throw Error(path, "camera_matrix: expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  }
  cam.fx = K.at<double>(0, 0);
  cam.fy = K.at<double>(1, 1);
  cam.cx = K.at<double>(0, 2);
  cam.cy = K.at<double>(1, 2);
  validateIntrinsics(cam, path);

  const cv::FileNode dist_node = fs["distortion_coefficients"];
  if (dist_node.empty() || dist_node.isNone())
    throw Error(path, "distortion_coefficients: missing");
  cv::Mat dist;
  try {
    dist_node >> dist;
  } catch (const cv::Exception&) {
    throw Error(path, "distortion_coefficients: expected an !!opencv-matrix");
  }
  const int count = static_cast<int>(dist.total());
  if (dist.empty() || (dist.rows != 1 && dist.cols != 1) || (count != 4 && count != 5)) {
    throw Error(path, "distortion_coefficients: expected 4 or 5 values k1 k2 p1 p2 [k3]");
  }
  dist = dist.reshape(1, 1);
  dist.convertTo(dist, CV_64F);
  for (int i = 0; i < count; ++i) {
    cam.distortion[i] = dist.at<double>(0, i);
    if (!std::isfinite(cam.distortion[i])) {
      throw Error(path, "distortion_coefficients: non-finite entry");
    }
  }

  const bool has_B = !fs["T_B_C"].empty() && !fs["T_B_C"].isNone();
  const bool has_F = !fs["T_F_C"].empty() && !fs["T_F_C"].isNone();
  if (has_B && has_F) throw Error(path, "T_B_C and T_F_C: expected only one extrinsic");
  if (has_B || has_F) {
    const std::string key = has_B ? "T_B_C" : "T_F_C";
    const cv::Mat T = readMatrix(fs, path, key, 4, 4);
    Eigen::Matrix4d T_e;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) T_e(r, c) = T.at<double>(r, c);
    }
    cam.T_mount_C = poseFromMatrix(T_e, path + ": " + key);
    cam.mount_frame = has_B ? "platform" : "lwr_flange";
  }
  const cv::FileNode mount = fs["mount_frame"];
  if (!mount.empty() && !mount.isNone()) {
    if (!mount.isString()) throw Error(path, "mount_frame: expected a string");
    const std::string value = static_cast<std::string>(mount);
    if (value != "platform" && value != "lwr_flange") {
      throw Error(path, "mount_frame: expected 'platform' or 'lwr_flange', got '" + value + "'");
    }
    // A mount without its extrinsic would place the camera at the mount's origin (identity).
    const std::string key = value == "platform" ? "T_B_C" : "T_F_C";
    if (!has_B && !has_F)
      throw Error(path, key + ": missing (mount_frame '" + value + "' needs it)");
    if (cam.mount_frame != value) {
      throw Error(path, "mount_frame '" + value + "' disagrees with the extrinsic key " +
                            (has_B ? "T_B_C (platform)" : "T_F_C (lwr_flange)"));
    }
  }
  return cam;
}

}  // namespace

CameraModel loadCameraCalibration(const std::string& path) {
  requireReadableFile(path, "calibration file");
  if (flowNestingDepth(path, kMaxFlowDepth) > kMaxFlowDepth) {
    throw Error(path, "not a camera file: [ ] or { } nested deeper than " +
                          std::to_string(kMaxFlowDepth) + " levels");
  }
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML)) {
      throw Error(path, "not an OpenCV FileStorage YAML file");
    }
    // OpenCV asserts (throws cv::Exception) on a node of an unexpected type: every one of those
    // is a bad file, named as such.
    return readCameraFile(fs, path);
  } catch (const cv::Exception& e) {
    throw Error(path, "not a valid OpenCV FileStorage camera file (" + std::string(e.err) + ")");
  }
}

void requireExtrinsics(const CameraModel& cam, const std::string& path, const std::string& user,
                       const std::string& expected_mount) {
  if (cam.mount_frame.empty()) {
    const std::string key = expected_mount == "lwr_flange" ? "T_F_C"
                            : expected_mount == "platform" ? "T_B_C"
                                                           : "T_B_C or T_F_C";
    throw Error(path, key + ": missing: " + user +
                          " needs the camera's pose on the robot, and this file has intrinsics "
                          "only (write a complete file with `samfov calib eye-to-hand` for a "
                          "platform camera, `samfov calib hand-eye` for a flange camera)");
  }
  if (!expected_mount.empty() && cam.mount_frame != expected_mount) {
    throw Error(path, "mount_frame is '" + cam.mount_frame + "', but " + user +
                          " expects a camera on '" + expected_mount + "'");
  }
}

void saveCameraCalibration(const std::string& path, const CameraModel& cam,
                           const CalibrationExtras& extras) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML)) {
      throw Error(path, "cannot open for writing");
    }
  } catch (const cv::Exception&) {
    throw Error(path, "cannot open for writing");
  }
  if (!cam.name.empty()) fs << "camera_name" << cam.name;
  fs << "image_width" << cam.width << "image_height" << cam.height;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  fs << "camera_matrix" << K;
  cv::Mat dist(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) dist.at<double>(0, i) = cam.distortion[i];
  fs << "distortion_coefficients" << dist;
  if (!cam.mount_frame.empty()) {  // no mount: an intrinsics-only file, never an identity pose
    cv::Mat T(4, 4, CV_64F);
    const Eigen::Matrix4d T_e = cam.T_mount_C.matrix();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) T.at<double>(r, c) = T_e(r, c);
    }
    fs << (cam.mount_frame == "lwr_flange" ? "T_F_C" : "T_B_C") << T;
    fs << "mount_frame" << cam.mount_frame;
  }
  for (const auto& [key, value] : extras) fs << key << value;
  fs.release();
}

std::vector<KalibrCamera> loadKalibrCamchain(const std::string& path) {
  const yaml::Node root = yaml::loadFile(path);
  if (!root.isMap()) root.fail("expected a map of cameras (cam0, cam1, ...)");
  std::vector<KalibrCamera> cameras;
  for (int index = 0;; ++index) {
    const std::string key = "cam" + std::to_string(index);
    if (!root.has(key)) break;
    const yaml::Node node = root[key];
    KalibrCamera out;
    out.camera.name = key;
    const std::string model = node["camera_model"].asString();
    if (model != "pinhole") node["camera_model"].fail("expected 'pinhole', got '" + model + "'");
    const std::string dist_model = node["distortion_model"].asString();
    if (dist_model != "radtan") {
      node["distortion_model"].fail("expected 'radtan', got '" + dist_model + "'");
    }
    const std::vector<double> k = node["intrinsics"].asDoubles(4);
    out.camera.fx = k[0];
    out.camera.fy = k[1];
    out.camera.cx = k[2];
    out.camera.cy = k[3];
    if (!(k[0] > 0.0) || !(k[1] > 0.0)) node["intrinsics"].fail("expected fu > 0 and fv > 0");
    const yaml::Node dist_node = node["distortion_coeffs"];
    const std::vector<double> d = dist_node.asDoubles();
    if (d.size() != 4 && d.size() != 5) dist_node.fail("expected 4 values [k1 k2 p1 p2]");
    for (std::size_t i = 0; i < d.size(); ++i) out.camera.distortion[i] = d[i];
    const std::vector<double> res = node["resolution"].asDoubles(2);
    if (!(res[0] >= 1.0) || !(res[1] >= 1.0) || res[0] != std::floor(res[0]) ||
        res[1] != std::floor(res[1]) || res[0] > kMaxImageSide || res[1] > kMaxImageSide) {
      node["resolution"].fail("expected two integers [width, height] in 1.." +
                              std::to_string(kMaxImageSide));
    }
    out.camera.width = static_cast<int>(res[0]);
    out.camera.height = static_cast<int>(res[1]);
    auto readPose = [](const yaml::Node& pose_node) {
      if (!pose_node.isSequence() || pose_node.size() != 4) {
        pose_node.fail("expected a 4x4 matrix (4 rows of 4 numbers)");
      }
      Eigen::Matrix4d T;
      for (int r = 0; r < 4; ++r) {
        const std::vector<double> row = pose_node.at(r).asDoubles(4);
        for (int c = 0; c < 4; ++c) T(r, c) = row[c];
      }
      return poseFromMatrix(T, pose_node.where());
    };
    if (node.has("T_cam_imu")) {
      out.has_T_cam_imu = true;
      out.T_cam_imu = readPose(node["T_cam_imu"]);
    }
    if (node.has("T_cn_cnm1")) {
      out.has_T_cn_cnm1 = true;
      out.T_cn_cnm1 = readPose(node["T_cn_cnm1"]);
    }
    cameras.push_back(out);
  }
  if (cameras.empty()) root.fail("expected at least one camera 'cam0'");
  return cameras;
}

}  // namespace samfov
