#include "samfov/dataset/sensor_yaml.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "samfov/core/error.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov::dataset {
namespace {

std::string num(double v) {
  std::string s = shortestText(v);
  // YAML readers (and EuRoC's files) write floats with a point: 0 -> 0.0.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

/// A YAML scalar for free text: plain when YAML reads it back as the same string, else quoted.
std::string scalar(const std::string& text) {
  const bool plain = !text.empty() && text.find(": ") == std::string::npos &&
                     text.find(" #") == std::string::npos && text.back() != ':' &&
                     std::string("-?:,[]{}#&*!|>'\"%@`").find(text.front()) == std::string::npos &&
                     text.front() != ' ' && text.back() != ' ' &&
                     text.find('\n') == std::string::npos;
  if (plain) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c == '\n' ? ' ' : c;
  }
  return quoted + "\"";
}

std::string matrixBlock(const Eigen::Isometry3d& T) {
  std::ostringstream out;
  out << "  cols: 4\n  rows: 4\n  data: [";
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      out << num(T.matrix()(r, c)) << (r == 3 && c == 3 ? "]\n" : c == 3 ? ",\n         " : ", ");
    }
  }
  return out.str();
}

Eigen::Isometry3d readMatrix(const yaml::Node& node) {
  if (!node.isMap()) node.fail("expected {cols: 4, rows: 4, data: [16 numbers]}");
  if (node["cols"].asInt() != 4 || node["rows"].asInt() != 4)
    node.fail("expected cols: 4, rows: 4");
  const std::vector<double> d = node["data"].asDoubles(16);
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = d[static_cast<std::size_t>(4 * r + c)];
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0.0 ||
      (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    node.fail("expected a rigid transform (orthonormal rotation, det +1, last row 0 0 0 1)");
  }
  // Re-orthonormalise, so that a file written with few digits gives an exact rotation.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixU() * svd.matrixV().transpose();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

}  // namespace

std::string sensorYamlText(const CameraSensor& sensor) {
  const CameraModel& cam = sensor.camera;
  std::ostringstream out;
  out << "# General sensor definitions.\n";
  out << "sensor_type: camera\n";
  out << "comment: " << scalar(sensor.comment.empty() ? cam.name : sensor.comment) << "\n\n";
  out << "# Sensor extrinsics wrt. the body-frame.\n";
  out << "T_BS:\n" << matrixBlock(cam.T_mount_C) << "\n";
  out << "# Camera specific definitions.\n";
  out << "rate_hz: " << shortestText(sensor.rate_hz) << "\n";  // an integer rate as EuRoC: 20
  out << "resolution: [" << cam.width << ", " << cam.height << "]\n";
  out << "camera_model: pinhole\n";
  out << "intrinsics: [" << num(cam.fx) << ", " << num(cam.fy) << ", " << num(cam.cx) << ", "
      << num(cam.cy) << "] #fu, fv, cu, cv\n";
  out << "distortion_model: radial-tangential\n";
  out << "distortion_coefficients: [" << num(cam.distortion[0]) << ", " << num(cam.distortion[1])
      << ", " << num(cam.distortion[2]) << ", " << num(cam.distortion[3]) << "]\n\n";
  out << "# samfov (ignored by ASL readers): the camera's name, the body of T_BS (platform or\n"
         "# lwr_flange), OpenCV's k3, and in simulated recordings the true extrinsics.\n";
  out << "camera_name: " << scalar(cam.name) << "\n";
  if (!cam.mount_frame.empty()) out << "mount_frame: " << scalar(cam.mount_frame) << "\n";
  if (cam.distortion[4] != 0.0) out << "distortion_k3: " << num(cam.distortion[4]) << "\n";
  if (sensor.T_BS_true) out << "T_BS_true:\n" << matrixBlock(*sensor.T_BS_true);
  return out.str();
}

void writeSensorYaml(const std::string& path, const CameraSensor& sensor) {
  std::ofstream out(path);
  if (!out) throw Error(path, "cannot open sensor.yaml for writing");
  out << sensorYamlText(sensor);
  if (!out) throw Error(path, "cannot write sensor.yaml");
}

CameraSensor readSensorYaml(const std::string& path, const std::string& name_fallback) {
  const yaml::Node root = yaml::loadFile(path);
  if (!root.isMap()) root.fail("expected a map of EuRoC sensor keys");
  if (root.has("sensor_type") && root["sensor_type"].asString() != "camera") {
    root["sensor_type"].fail("expected 'camera', got '" + root["sensor_type"].asString() + "'");
  }
  const std::string model = root.getString("camera_model", "pinhole");
  if (model != "pinhole") root["camera_model"].fail("expected 'pinhole', got '" + model + "'");
  const std::string dist = root.getString("distortion_model", "radial-tangential");
  if (dist != "radial-tangential" && dist != "radtan") {
    root["distortion_model"].fail("expected 'radial-tangential', got '" + dist + "'");
  }
  CameraSensor s;
  CameraModel& cam = s.camera;
  cam.name = root.getString("camera_name", name_fallback);
  cam.T_mount_C = readMatrix(root["T_BS"]);
  const std::vector<double> res = root["resolution"].asDoubles(2);
  if (res[0] < 1 || res[1] < 1 || res[0] != std::floor(res[0]) || res[1] != std::floor(res[1])) {
    root["resolution"].fail("expected [width, height], positive integers");
  }
  cam.width = static_cast<int>(res[0]);
  cam.height = static_cast<int>(res[1]);
  const std::vector<double> k = root["intrinsics"].asDoubles(4);
  if (k[0] <= 0.0 || k[1] <= 0.0) root["intrinsics"].fail("expected fu, fv > 0");
  cam.fx = k[0];
  cam.fy = k[1];
  cam.cx = k[2];
  cam.cy = k[3];
  const yaml::Node d = root["distortion_coefficients"];
  const std::vector<double> dc = d.asDoubles();
  if (dc.size() != 4 && dc.size() != 5) d.fail("expected [k1, k2, p1, p2] (or with k3)");
  for (std::size_t i = 0; i < dc.size(); ++i) cam.distortion[i] = dc[i];
  cam.distortion[4] = root.getDouble("distortion_k3", dc.size() == 5 ? dc[4] : 0.0);
  cam.mount_frame = root.getString("mount_frame", "");
  s.rate_hz = root.getDouble("rate_hz", 0.0);
  s.comment = root.getString("comment", "");
  if (root.has("T_BS_true")) s.T_BS_true = readMatrix(root["T_BS_true"]);
  return s;
}

}  // namespace samfov::dataset
