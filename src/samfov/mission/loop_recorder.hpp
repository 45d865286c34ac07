#pragma once
/// @file
/// `--record DIR` of `samfov run` and `samfov sim`: a closed loop's cameras, measured joint
/// states and the truth written as a dataset in the ASL/EuRoC layout (samfov/dataset,
/// datasets/README.md), as a robot would have recorded them:
/// - cam0/, cam1/: the grey images the loop exposed (with their noise and blur), each at its
///   mid-exposure time, every `image_every`-th exposure; sensor.yaml's T_BS is the calibration
///   the robot's perception uses, T_BS_true the simulator's;
/// - joints/: the measured q and qd (and the IMU's tilt with a suspended platform), one row every
///   `joint_every` control periods (1 kHz by default);
/// - groundtruth/: at every recorded exposure, the true box and hole poses (the scene), the true
///   camera poses in W and the true platform tilt.
/// Timestamps are the simulated time plus dataset::kRecordingEpochNs. The loop's images are
/// only read, never changed: a recorded run is the same run as an unrecorded one.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "samfov/control/robot_interface.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/perception/camera_model.hpp"

namespace samfov {
struct RenderResult;
namespace dataset {
class DatasetWriter;
}
}  // namespace samfov

namespace samfov::mission {

struct RecordSpec {
  std::string dir;      // the dataset folder; empty: no recording
  int image_every = 1;  // record every N-th exposure (both cameras), N >= 1
  int joint_every = 1;  // one joints/ row every N control periods, N >= 1
  /// 0..9, the pixels are the same. On the loop's noisy images 9 is ~6 % smaller than 1 and
  /// ~5x slower (cam0 + cam1: ~155 against ~33 ms per exposure on this machine).
  int png_compression = 1;
};

/// What a recording wrote and what it cost.
struct RecordStats {
  int images[2] = {0, 0};  // per camera
  int joint_rows = 0;
  int groundtruth_rows = 0;
  double wall_s = 0.0;  // time spent in the recorder (PNG encoding, files)
};

class LoopRecorder {
 public:
  /// `believed` / `truth`: each camera as perception uses it and as the renderer draws it (the
  /// same without a calibration error); `camera_rate_hz` the loop's exposure rate. Writes the
  /// folders and sensor.yaml files. Throws samfov::Error (naming the path or the option) on an
  /// unwritable folder or a bad spec.
  LoopRecorder(const RecordSpec& spec, const std::vector<CameraModel>& believed,
               const std::vector<CameraModel>& truth, double camera_rate_hz, const Scene& scene,
               bool imu_columns);
  ~LoopRecorder();
  LoopRecorder(const LoopRecorder&) = delete;
  LoopRecorder& operator=(const LoopRecorder&) = delete;

  /// Every control period, the measured state at `t_ns` (simulated time).
  void addJointState(std::int64_t t_ns, const RobotState& state);
  /// True if exposure number `exposure_index` (0, 1, ...) is recorded.
  bool records(int exposure_index) const;
  /// One camera's image of an exposure at mid-exposure time `t_ns`, with the camera's true pose
  /// and the platform's true tilt; ignored unless records(exposure_index).
  void addImage(int exposure_index, std::int64_t t_ns, std::size_t camera,
                const RenderResult& image, const Eigen::Isometry3d& T_W_C_true,
                double platform_roll, double platform_pitch);
  /// Writes the last ground-truth row and closes the files.
  void close();
  const RecordStats& stats() const { return stats_; }
  const std::string& dir() const { return spec_.dir; }

 private:
  void flushTruth();

  RecordSpec spec_;
  std::unique_ptr<dataset::DatasetWriter> writer_;
  std::vector<std::string> names_;
  Eigen::Isometry3d T_W_O_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_W_H_ = Eigen::Isometry3d::Identity();
  bool imu_columns_ = false;
  long joint_calls_ = 0;
  bool truth_pending_ = false;
  struct PendingTruth;
  std::unique_ptr<PendingTruth> truth_;
  RecordStats stats_;
};

/// One line for the run's notes: what was recorded where, and the recorder's cost.
std::string recordSummary(const LoopRecorder& recorder);

}  // namespace samfov::mission
