#pragma once
/// @file
/// Evaluates one recorded sequence (a dataset folder, dataset_reader.hpp) frame by frame, in
/// timestamp order across the cameras, with samfov's own perception as the closed loop runs it:
/// the tracked AprilTag detector, the box pose, the hole detector and the world-frame
/// TargetTracker fed with the recorded joint states (interpolated at each image's timestamp).
/// Against the ground truth (when the dataset has groundtruth/), it measures the errors; with
/// the FoV module's occlusion oracle at the recorded joint state it flags every hidden target
/// feature; on cam0 frames it scores the recorded yaw and asks the FoV optimizer for the best.
///
/// A frame that cannot be evaluated (unreadable image, no joint state at its time) is skipped
/// with a named reason; nothing in one frame stops the sequence.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "samfov/dataset/dataset_reader.hpp"
#include "samfov/eval/eval_options.hpp"
#include "samfov/eval/frame_row.hpp"
#include "samfov/fov/fov_config.hpp"
#include "samfov/model/robot_model.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/perception/camera_model.hpp"

namespace samfov::eval {

/// Something of a sequence that was not evaluated: a reader's issue or a skipped frame.
struct Skipped {
  std::string file;    // the file (an image, a data.csv) or folder
  int line = 0;        // 1-based line of a CSV row; 0 for a whole file or folder
  std::string reason;  // "missing_image", "truncated_image", "no_joint_state", ...
  std::string detail;  // one line
  bool frame = false;  // a camera frame was lost by it (counted in frames_skipped)
};

struct SequenceResult {
  std::string name;  // the dataset folder's name
  std::string dir;
  std::vector<FrameRow> rows;    // evaluated frames, in timestamp order
  std::vector<Skipped> skipped;  // the reader's issues (repairs included) and skipped frames
  int frames_total = 0;          // rows of the cameras' data.csv files that name an image
  int frames_skipped = 0;
  bool has_groundtruth = false;
  double wall_s = 0.0;
};

class SequenceEvaluator {
 public:
  /// `cameras`: fallbacks by name for a camera whose sensor.yaml is missing or names no mount.
  SequenceEvaluator(const RobotModel& model, const Scene& scene, const fov::FovConfig& fov_config,
                    std::vector<CameraModel> cameras, const EvalOptions& options = {});
  ~SequenceEvaluator();

  /// `progress(frames_done)` is called after every frame (skipped ones too).
  SequenceResult evaluate(const dataset::Dataset& data,
                          const std::function<void(int)>& progress = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace samfov::eval
