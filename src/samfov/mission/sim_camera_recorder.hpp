#pragma once
/// @file
/// `samfov sim SCENARIO --record DIR`: a scenario has no cameras, so the recorder renders cam0
/// and cam1 itself, as `samfov run` does: from the simulator's true state in the control period
/// whose time is the mid-exposure time, with the robot at the platform's true tilt, in the
/// renderer's loop mode with the cameras' noise and cam0's motion blur (|qd0| x exposure x fx).
/// The images, the measured joint states and the truth go to a LoopRecorder. Only the recorded
/// exposures are rendered (every `record.image_every`-th).

#include <cstdint>
#include <memory>
#include <string>

#include "samfov/mission/loop_recorder.hpp"
#include "samfov/mission/mission_spec.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"
#include "samfov/sim/bullet_simulator.hpp"

namespace samfov {
class SceneRenderer;
}

namespace samfov::mission {

struct SimRecordSpec {
  RecordSpec record;
  std::string scene_path;  // empty: models/scene.yaml
  /// The cameras as simulated sensors (mission_spec.hpp; the mission's defaults). An empty
  /// calibration_path means calib/cam0.yaml, calib/cam1.yaml. Latency plays no part here.
  CameraSensorSpec cam0;
  CameraSensorSpec cam1;
  double camera_rate_hz = 30.0;
  std::uint64_t seed = 1;  // the image noise (runScenario uses the scenario's noise seed)
};

class SimCameraRecorder {
 public:
  /// Loads the scene and the camera files, starts the renderer (EGL) and the recorder. Throws
  /// samfov::Error naming the file on a bad scene or camera file or an unwritable folder.
  SimCameraRecorder(const SimRecordSpec& spec, const RobotModel& truth, double period_s);
  ~SimCameraRecorder();
  SimCameraRecorder(const SimCameraRecorder&) = delete;
  SimCameraRecorder& operator=(const SimCameraRecorder&) = delete;

  /// Control period k (time k * period_s): records the measured state and, at an exposure,
  /// renders and records both cameras from the simulator's truth. Call before sim.advance().
  void step(long k, const RobotState& measured, const BulletSimulator& sim);
  void close();
  const RecordStats& stats() const { return recorder_->stats(); }
  const LoopRecorder& recorder() const { return *recorder_; }
  double renderWallS() const { return render_s_; }
  const std::string& dir() const { return recorder_->dir(); }

 private:
  SimRecordSpec spec_;
  const RobotModel& truth_;
  double period_s_;
  std::vector<CameraSensorSpec> sensors_;
  std::vector<CameraModel> cameras_;
  std::unique_ptr<Scene> scene_;
  std::unique_ptr<SceneRenderer> renderer_;
  std::unique_ptr<RenderResult> image_;
  std::unique_ptr<LoopRecorder> recorder_;
  RobotData data_;
  long next_exposure_step_ = 0;
  int exposure_index_ = 0;
  double render_s_ = 0.0;
};

}  // namespace samfov::mission
