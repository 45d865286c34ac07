#include "samfov/perception/camera_io.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <opencv2/core.hpp>

#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov {
namespace {

// An !!opencv-matrix ({rows, cols, dt, data}) as a rows x cols CV_64F matrix of finite numbers.
cv::Mat readMatrix(const yaml::Node& root, const std::string& key, int rows, int cols,
                   bool allow_transposed = false) {
  if (!root.has(key)) root.fail(key + ": missing");
  const yaml::Node node = root[key];
  if (!node.isMap() || !node.has("rows") || !node.has("cols") || !node.has("data")) {
    node.fail("expected an !!opencv-matrix (rows, cols, dt, data)");
  }
  node.requireOnlyKeys({"rows", "cols", "dt", "data"});
  int r = node["rows"].asInt(), c = node["cols"].asInt();
  const std::vector<double> data = node["data"].asDoubles();  // finite numbers
  if (r < 1 || c < 1 || r > 16 || c > 16 || data.size() != static_cast<std::size_t>(r * c)) {
    node.fail("expected rows x cols values in data, got " + std::to_string(data.size()));
  }
  cv::Mat m(r, c, CV_64F);
  for (int i = 0; i < r * c; ++i) m.at<double>(i / c, i % c) = data[static_cast<std::size_t>(i)];
  if (allow_transposed && r == cols && c == rows) {
    m = m.t();
    std::swap(r, c);
  }
  if (r != rows || c != cols) {
    node.fail("expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix, got " +
              std::to_string(r) + "x" + std::to_string(c));
  }
  return m;
}

// The largest image side a camera file may give (px): larger sizes are typos, and would have
// the renderer and the detectors allocate gigabytes.
constexpr int kMaxImageSide = 32768;

int readImageSide(const yaml::Node& root, const std::string& key) {
  if (!root.has(key)) root.fail(key + ": missing");
  const yaml::Node node = root[key];
  const std::string expected = "expected an integer in 1.." + std::to_string(kMaxImageSide);
  int value = 0;
  if (!node.node.IsScalar() || !YAML::convert<int>::decode(node.node, value)) node.fail(expected);
  if (value <= 0 || value > kMaxImageSide) node.fail(expected + ", got " + std::to_string(value));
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

// A camera file as OpenCV writes it, read with samfov's strict YAML (yaml-cpp): OpenCV's own
// FileStorage parser throws std::length_error on some malformed files, hangs on others and
// overflows the stack on deep nesting (tests/fuzz/regressions/camera_yaml). OpenCV's "%YAML:1.0"
// first line is not YAML 1.2 and is dropped; duplicate keys are refused as in every samfov file.
yaml::Node loadCameraYaml(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  if (yaml.rfind("%YAML:", 0) == 0) {
    const std::size_t eol = yaml.find('\n');
    yaml = eol == std::string::npos ? std::string() : "#" + yaml.substr(0, eol) + yaml.substr(eol);
  }
  return yaml::loadString(yaml, path);
}

CameraModel readCameraFile(const yaml::Node& root, const std::string& path) {
  if (!root.isMap()) {
    root.fail("expected a map of keys (image_width, image_height, camera_matrix, ...)");
  }
  CameraModel cam;
  if (root.has("camera_name") && root["camera_name"].node.IsScalar()) {
    cam.name = root["camera_name"].asString();
  }
  cam.width = readImageSide(root, "image_width");
  cam.height = readImageSide(root, "image_height");
  const cv::Mat K = readMatrix(root, "camera_matrix", 3, 3);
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

  // 1x4, 1x5, 4x1 or 5x1.
  if (!root.has("distortion_coefficients")) root.fail("distortion_coefficients: missing");
  const yaml::Node dist_node = root["distortion_coefficients"];
  int count = 0;
  for (int n : {4, 5}) {
    for (bool column : {false, true}) {
      if (!dist_node.isMap() || !dist_node.has("rows") || !dist_node.has("cols")) continue;
      const yaml::Node rows = dist_node["rows"], cols = dist_node["cols"];
      int r = 0, c = 0;
      if (!YAML::convert<int>::decode(rows.node, r) || !YAML::convert<int>::decode(cols.node, c)) {
        continue;
      }
      if (r == (column ? n : 1) && c == (column ? 1 : n)) count = n;
    }
  }
  if (count == 0) {
    dist_node.fail("expected an !!opencv-matrix of 4 or 5 values k1 k2 p1 p2 [k3]");
  }
  const cv::Mat dist = readMatrix(root, "distortion_coefficients", 1, count, true);
  for (int i = 0; i < count; ++i) cam.distortion[i] = dist.at<double>(0, i);

  const bool has_B = root.has("T_B_C");
  const bool has_F = root.has("T_F_C");
  if (has_B && has_F) throw Error(path, "T_B_C and T_F_C: expected only one extrinsic");
  if (has_B || has_F) {
    const std::string key = has_B ? "T_B_C" : "T_F_C";
    const cv::Mat T = readMatrix(root, key, 4, 4);
    Eigen::Matrix4d T_e;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) T_e(r, c) = T.at<double>(r, c);
    }
    cam.T_mount_C = poseFromMatrix(T_e, path + ": " + key);
    cam.mount_frame = has_B ? "platform" : "lwr_flange";
  }
  if (root.has("mount_frame")) {
    const yaml::Node mount = root["mount_frame"];
    if (!mount.node.IsScalar()) mount.fail("expected a string");
    const std::string value = mount.asString();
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
  return readCameraFile(loadCameraYaml(path), path);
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
