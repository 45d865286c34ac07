#include "samfov/mission/sim_camera_recorder.hpp"

#include <chrono>
#include <cmath>

#include "samfov/core/error.hpp"
#include "samfov/mission/loop_setup.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/perception/default_camera_path.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov::mission {

SimCameraRecorder::SimCameraRecorder(const SimRecordSpec& spec, const RobotModel& truth,
                                     double period_s)
    : spec_(spec), truth_(truth), period_s_(period_s) {
  if (!(spec.camera_rate_hz > 0.0) || spec.camera_rate_hz * period_s > 1.0) {
    throw Error("camera_rate_hz", "expected a rate in (0, 1 / control period]");
  }
  scene_ = std::make_unique<Scene>(
      loadScene(spec.scene_path.empty() ? defaultScenePath() : spec.scene_path));
  sensors_ = {spec.cam0, spec.cam1};
  for (std::size_t i = 0; i < 2; ++i) {
    std::string& path = sensors_[i].calibration_path;
    if (path.empty()) path = defaultCameraPath(i == 0 ? "cam0" : "cam1");
    CameraModel cam = loadCameraCalibration(path);
    requireExtrinsics(cam, path, i == 0 ? "the recorder's cam0" : "the recorder's cam1",
                      i == 0 ? "platform" : "lwr_flange");
    cameraMountFrame(truth, cam);  // throws when the robot lacks the mount
    cameras_.push_back(cam);
  }
  renderer_ = std::make_unique<SceneRenderer>(truth, *scene_);
  image_ = std::make_unique<RenderResult>();
  // No calibration error in a scenario: the believed cameras are the true ones.
  recorder_ = std::make_unique<LoopRecorder>(spec.record, cameras_, cameras_, spec.camera_rate_hz,
                                             *scene_, true);
}

SimCameraRecorder::~SimCameraRecorder() = default;

void SimCameraRecorder::step(long k, const RobotState& measured, const BulletSimulator& sim) {
  const std::int64_t t_ns = static_cast<std::int64_t>(std::llround(k * period_s_ * 1e9));
  recorder_->addJointState(t_ns, measured);
  if (k != next_exposure_step_) return;
  const int index = exposure_index_++;
  next_exposure_step_ = std::lround(exposure_index_ / spec_.camera_rate_hz / period_s_);
  if (!recorder_->records(index)) return;
  const PlatformTiltState tilt = sim.platformTilt();
  const Eigen::Isometry3d T_W_root =
      sim.params().suspension.enabled ? tiltTransform(tilt.roll, tilt.pitch, sim.suspensionPoint())
                                      : Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_W_C[2];
  for (std::size_t i = 0; i < 2; ++i) {
    const CameraSensorSpec& sensor = sensors_[i];
    T_W_C[i] = T_W_root * cameraPoseInWorld(truth_, data_, sim.trueQ(), cameras_[i]);
    RenderOptions ro = loopRenderOptions();
    ro.supersample = sensor.supersample;
    ro.T_W_robot = T_W_root;
    ro.want_rgb = false;
    ro.noise_std = sensor.noise_std;
    ro.seed = spec_.seed * 1000003ULL + static_cast<std::uint64_t>(index) * 2 + i;
    if (i == 0) ro.motion_blur_px = std::abs(sim.trueQd()[0]) * sensor.exposure_s * cameras_[i].fx;
    const auto r0 = std::chrono::steady_clock::now();
    renderer_->render(cameras_[i], T_W_C[i], sim.trueQ(), ro, image_.get());
    render_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    recorder_->addImage(index, t_ns, i, *image_, T_W_C[i], tilt.roll, tilt.pitch);
  }
}

void SimCameraRecorder::close() { recorder_->close(); }

}  // namespace samfov::mission
