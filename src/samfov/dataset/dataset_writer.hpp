#pragma once
/// @file
/// Writes a dataset folder in the ASL/EuRoC layout of dataset_types.hpp (datasets/README.md):
/// one folder per camera with data.csv, data/<ns>.png and sensor.yaml, joints/data.csv and
/// groundtruth/data.csv. The joint and ground-truth files are created with their first sample,
/// so a recording without ground truth has no groundtruth/ folder. Not real-time: PNG encoding
/// costs milliseconds per image.

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "samfov/dataset/dataset_types.hpp"

namespace samfov::dataset {

struct DatasetWriterOptions {
  int png_compression = 9;  // 0 (fast, large) .. 9 (slow, smallest); the pixels are the same
  /// Write the imu_roll / imu_pitch columns in joints/data.csv (samfov's extra columns).
  bool joint_imu_columns = false;
};

class DatasetWriter {
 public:
  /// Creates `dir` and one folder per camera (named by camera.name, e.g. cam0) with its
  /// sensor.yaml and the header of data.csv. Throws samfov::Error naming the path when a
  /// folder or file cannot be created, two cameras share a name, or a camera's data/ folder
  /// already holds files (a new recording never mixes with an old one).
  DatasetWriter(const std::string& dir, const std::vector<CameraSensor>& cameras,
                const DatasetWriterOptions& options = {});
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  /// Writes camera `camera`'s image (8-bit grey, row-major, `stride` bytes per row) as
  /// data/<timestamp_ns>.png and its data.csv row. Throws samfov::Error naming the file when it
  /// cannot be written, or when the timestamp does not increase for that camera.
  void addImage(std::size_t camera, std::int64_t timestamp_ns, const std::uint8_t* gray, int width,
                int height, int stride);
  /// Appends a row to joints/data.csv (timestamps must increase; throws otherwise).
  void addJointState(const JointSample& sample);
  /// Appends a row to groundtruth/data.csv; the T_W_C columns are those of the writer's
  /// cameras, empty where the sample has no pose.
  void addGroundTruth(const GroundTruthSample& sample);
  /// Flushes and closes every file (also done by the destructor, which does not throw).
  void close();

  const std::string& dir() const { return dir_; }
  int imagesWritten(std::size_t camera) const;
  int jointRowsWritten() const { return joint_rows_; }
  int groundTruthRowsWritten() const { return truth_rows_; }

 private:
  std::string dir_;
  DatasetWriterOptions options_;
  std::vector<CameraSensor> cameras_;
  std::vector<std::unique_ptr<std::ofstream>> camera_csv_;
  std::vector<std::int64_t> last_image_ns_;
  std::vector<int> images_;
  std::unique_ptr<std::ofstream> joints_;
  std::unique_ptr<std::ofstream> truth_;
  std::int64_t last_joint_ns_ = 0;
  int joint_rows_ = 0;
  int truth_rows_ = 0;
};

}  // namespace samfov::dataset
