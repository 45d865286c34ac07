#include "samfov/mission/loop_recorder.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "samfov/core/error.hpp"
#include "samfov/dataset/dataset_writer.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov::mission {
namespace {

using Clock = std::chrono::steady_clock;

class Timer {
 public:
  explicit Timer(double* total) : total_(total), start_(Clock::now()) {}
  ~Timer() { *total_ += std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  double* total_;
  Clock::time_point start_;
};

}  // namespace

struct LoopRecorder::PendingTruth {
  dataset::GroundTruthSample sample;
};

LoopRecorder::LoopRecorder(const RecordSpec& spec, const std::vector<CameraModel>& believed,
                           const std::vector<CameraModel>& truth, double camera_rate_hz,
                           const Scene& scene, bool imu_columns)
    : spec_(spec), imu_columns_(imu_columns), truth_(std::make_unique<PendingTruth>()) {
  Timer timer(&stats_.wall_s);
  if (spec.image_every < 1) {
    throw Error("--record-every",
                "expected an integer >= 1, got " + std::to_string(spec.image_every));
  }
  if (spec.joint_every < 1) {
    throw Error("--record-joints-every",
                "expected an integer >= 1, got " + std::to_string(spec.joint_every));
  }
  if (believed.size() != truth.size() || believed.size() > 2) {
    throw Error(spec.dir, "expected one or two cameras, each believed and true");
  }
  std::vector<dataset::CameraSensor> sensors;
  for (std::size_t i = 0; i < believed.size(); ++i) {
    dataset::CameraSensor s;
    s.camera = believed[i];
    s.camera.name = i == 0 ? "cam0" : "cam1";  // the folder names of the layout
    s.rate_hz = camera_rate_hz / spec.image_every;
    s.comment = s.camera.name + " on " + s.camera.mount_frame + ", samfov closed-loop recording";
    s.T_BS_true = truth[i].T_mount_C;
    names_.push_back(s.camera.name);
    sensors.push_back(s);
  }
  dataset::DatasetWriterOptions options;
  options.png_compression = spec.png_compression;
  options.joint_imu_columns = imu_columns;
  writer_ = std::make_unique<dataset::DatasetWriter>(spec.dir, sensors, options);
  T_W_O_ = scene.T_W_O;
  T_W_H_ = scene.T_W_H();
}

LoopRecorder::~LoopRecorder() {
  try {
    close();
  } catch (...) {
  }
}

void LoopRecorder::addJointState(std::int64_t t_ns, const RobotState& state) {
  if (!writer_ || (joint_calls_++ % spec_.joint_every) != 0) return;
  Timer timer(&stats_.wall_s);
  dataset::JointSample s;
  s.timestamp_ns = dataset::kRecordingEpochNs + t_ns;
  s.q = state.q;
  s.qd = state.qd;
  if (imu_columns_ && state.imu.valid) {
    s.imu_roll = state.imu.roll;
    s.imu_pitch = state.imu.pitch;
  }
  writer_->addJointState(s);
  ++stats_.joint_rows;
}

bool LoopRecorder::records(int exposure_index) const {
  return writer_ && exposure_index % spec_.image_every == 0;
}

void LoopRecorder::addImage(int exposure_index, std::int64_t t_ns, std::size_t camera,
                            const RenderResult& image, const Eigen::Isometry3d& T_W_C_true,
                            double platform_roll, double platform_pitch) {
  if (!records(exposure_index) || camera >= names_.size()) return;
  Timer timer(&stats_.wall_s);
  const std::int64_t stamp = dataset::kRecordingEpochNs + t_ns;
  if (truth_pending_ && truth_->sample.timestamp_ns != stamp) flushTruth();
  writer_->addImage(camera, stamp, image.gray.data(), image.width, image.height, image.width);
  ++stats_.images[camera];
  dataset::GroundTruthSample& g = truth_->sample;
  if (!truth_pending_) {
    g = dataset::GroundTruthSample();
    g.timestamp_ns = stamp;
    g.T_W_O = T_W_O_;
    g.T_W_H = T_W_H_;
    g.platform_roll = platform_roll;
    g.platform_pitch = platform_pitch;
    truth_pending_ = true;
  }
  g.T_W_C[names_[camera]] = T_W_C_true;
}

void LoopRecorder::flushTruth() {
  if (!truth_pending_) return;
  writer_->addGroundTruth(truth_->sample);
  ++stats_.groundtruth_rows;
  truth_pending_ = false;
}

void LoopRecorder::close() {
  if (!writer_) return;
  Timer timer(&stats_.wall_s);
  flushTruth();
  writer_->close();
  writer_.reset();
}

std::string recordSummary(const LoopRecorder& recorder) {
  const RecordStats& s = recorder.stats();
  const int exposures = std::max(s.images[0], s.images[1]);
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer),
                "recorded %s: %d cam0 and %d cam1 images, %d joint rows, %d ground-truth rows "
                "(%.1f s writing, %.0f ms per exposure)",
                recorder.dir().c_str(), s.images[0], s.images[1], s.joint_rows, s.groundtruth_rows,
                s.wall_s, exposures > 0 ? 1e3 * s.wall_s / exposures : 0.0);
  return buffer;
}

}  // namespace samfov::mission
