#include "samfov/dataset/dataset_writer.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <set>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "samfov/core/error.hpp"
#include "samfov/dataset/sensor_yaml.hpp"

namespace samfov::dataset {
namespace {

namespace fs = std::filesystem;

void makeDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir.string(), "cannot create the folder: " + ec.message());
}

std::unique_ptr<std::ofstream> openCsv(const fs::path& file) {
  auto out = std::make_unique<std::ofstream>(file);
  if (!*out) throw Error(file.string(), "cannot open for writing");
  return out;
}

}  // namespace

std::string shortestText(double v) {
  if (v == 0.0) return "0";  // also -0
  char buffer[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", digits, v);
    if (std::strtod(buffer, nullptr) == v) break;
  }
  return buffer;
}

namespace {

/// A number with enough digits to read back the double; NaN as an empty cell.
void cell(std::ostream& out, double v) {
  out << ',';
  if (!std::isfinite(v)) return;
  out << shortestText(v);
}

void poseCells(std::ostream& out, const Eigen::Isometry3d& T) {
  Eigen::Quaterniond q(T.linear());
  if (q.w() < 0.0) q.coeffs() *= -1.0;  // the same rotation, written with qw >= 0
  const Eigen::Vector3d p = T.translation();
  for (double v : {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()}) cell(out, v);
}

}  // namespace

std::string jointAngleColumn(int joint) { return "q" + std::to_string(joint) + " [rad]"; }
std::string jointRateColumn(int joint) { return "qd" + std::to_string(joint) + " [rad/s]"; }
std::array<std::string, 7> poseColumns(const std::string& prefix) {
  return {prefix + "_x [m]", prefix + "_y [m]", prefix + "_z [m]", prefix + "_qw",
          prefix + "_qx",    prefix + "_qy",    prefix + "_qz"};
}

DatasetWriter::DatasetWriter(const std::string& dir, const std::vector<CameraSensor>& cameras,
                             const DatasetWriterOptions& options)
    : dir_(dir), options_(options), cameras_(cameras) {
  if (options.png_compression < 0 || options.png_compression > 9) {
    throw Error(dir,
                "png_compression: expected 0..9, got " + std::to_string(options.png_compression));
  }
  makeDir(dir);
  std::set<std::string> names;
  for (const CameraSensor& sensor : cameras_) {
    const std::string& name = sensor.camera.name;
    if (name.empty() || !names.insert(name).second) {
      throw Error(dir, "camera name '" + name + "': expected a unique, non-empty folder name");
    }
    const fs::path cam_dir = fs::path(dir) / name;
    // Old images would stay beside the new ones (Kalibr's bag creator takes every PNG it finds).
    std::error_code ec;
    if (fs::is_directory(cam_dir / "data", ec) && !fs::is_empty(cam_dir / "data", ec)) {
      throw Error((cam_dir / "data").string(),
                  "already holds images: expected a new or empty dataset folder");
    }
    makeDir(cam_dir / "data");
    writeSensorYaml((cam_dir / "sensor.yaml").string(), sensor);
    camera_csv_.push_back(openCsv(cam_dir / "data.csv"));
    *camera_csv_.back() << '#' << kTimestampColumn << ',' << kFilenameColumn << '\n';
  }
  last_image_ns_.assign(cameras_.size(), std::numeric_limits<std::int64_t>::min());
  images_.assign(cameras_.size(), 0);
}

DatasetWriter::~DatasetWriter() {
  try {
    close();
  } catch (...) {
  }
}

void DatasetWriter::addImage(std::size_t camera, std::int64_t timestamp_ns,
                             const std::uint8_t* gray, int width, int height, int stride) {
  if (camera >= cameras_.size()) throw Error(dir_, "no camera " + std::to_string(camera));
  const std::string name = cameras_[camera].camera.name;
  const std::string file = std::to_string(timestamp_ns) + ".png";
  const fs::path path = fs::path(dir_) / name / "data" / file;
  if (timestamp_ns <= last_image_ns_[camera]) {
    throw Error(path.string(), "timestamp " + std::to_string(timestamp_ns) +
                                   " ns: expected more than the previous image's " +
                                   std::to_string(last_image_ns_[camera]));
  }
  if (width <= 0 || height <= 0 || stride < width || gray == nullptr) {
    throw Error(path.string(), "expected a non-empty 8-bit grey image");
  }
  const cv::Mat image(height, width, CV_8U, const_cast<std::uint8_t*>(gray),
                      static_cast<std::size_t>(stride));
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image, {cv::IMWRITE_PNG_COMPRESSION, options_.png_compression});
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw Error(path.string(), "cannot write the PNG");
  std::ofstream& csv = *camera_csv_[camera];
  csv << timestamp_ns << ',' << file << '\n';
  if (!csv) throw Error((fs::path(dir_) / name / "data.csv").string(), "cannot write");
  last_image_ns_[camera] = timestamp_ns;
  ++images_[camera];
}

void DatasetWriter::addJointState(const JointSample& sample) {
  const fs::path file = fs::path(dir_) / "joints" / "data.csv";
  if (!joints_) {
    makeDir(file.parent_path());
    joints_ = openCsv(file);
    *joints_ << '#' << kTimestampColumn;
    for (int i = 0; i < kDof; ++i) *joints_ << ',' << jointAngleColumn(i);
    for (int i = 0; i < kDof; ++i) *joints_ << ',' << jointRateColumn(i);
    if (options_.joint_imu_columns) *joints_ << ",imu_roll [rad],imu_pitch [rad]";
    *joints_ << '\n';
  } else if (sample.timestamp_ns <= last_joint_ns_) {
    throw Error(file.string(), "timestamp " + std::to_string(sample.timestamp_ns) +
                                   " ns: expected more than the previous sample's " +
                                   std::to_string(last_joint_ns_));
  }
  std::ostream& out = *joints_;
  out << sample.timestamp_ns;
  for (int i = 0; i < kDof; ++i) cell(out, sample.q[i]);
  for (int i = 0; i < kDof; ++i) cell(out, sample.qd[i]);
  if (options_.joint_imu_columns) {
    cell(out, sample.imu_roll);
    cell(out, sample.imu_pitch);
  }
  out << '\n';
  last_joint_ns_ = sample.timestamp_ns;
  ++joint_rows_;
}

void DatasetWriter::addGroundTruth(const GroundTruthSample& sample) {
  if (!truth_) {
    const fs::path file = fs::path(dir_) / "groundtruth" / "data.csv";
    makeDir(file.parent_path());
    truth_ = openCsv(file);
    *truth_ << '#' << kTimestampColumn;
    for (const char* prefix : {"box", "hole"})
      for (const std::string& c : poseColumns(prefix)) *truth_ << ',' << c;
    for (const CameraSensor& s : cameras_)
      for (const std::string& c : poseColumns(s.camera.name)) *truth_ << ',' << c;
    *truth_ << ",platform_roll [rad],platform_pitch [rad]\n";
  }
  std::ostream& out = *truth_;
  out << sample.timestamp_ns;
  poseCells(out, sample.T_W_O);
  poseCells(out, sample.T_W_H);
  for (const CameraSensor& s : cameras_) {
    const auto it = sample.T_W_C.find(s.camera.name);
    if (it != sample.T_W_C.end()) {
      poseCells(out, it->second);
    } else {
      out << ",,,,,,,";
    }
  }
  cell(out, sample.platform_roll);
  cell(out, sample.platform_pitch);
  out << '\n';
  ++truth_rows_;
}

void DatasetWriter::close() {
  for (auto& csv : camera_csv_) {
    if (csv && csv->is_open()) csv->close();
  }
  if (joints_ && joints_->is_open()) joints_->close();
  if (truth_ && truth_->is_open()) truth_->close();
}

int DatasetWriter::imagesWritten(std::size_t camera) const {
  return camera < images_.size() ? images_[camera] : 0;
}

}  // namespace samfov::dataset
