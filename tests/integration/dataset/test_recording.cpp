// `--record` of the closed loops, read back with the dataset reader: frame counts per camera are
// duration x rate, timestamps increase strictly at the camera period, the joints interpolated at
// an image's timestamp give (by forward kinematics, cameraPoseInWorld) the camera pose the loop
// rendered from, the ground truth is the scene's, samfov's own AprilTag pipeline on a recorded
// image finds the box where the truth has it, and recording does not change the run.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "samfov/dataset/dataset_reader.hpp"
#include "samfov/dataset/frame_image.hpp"
#include "samfov/dataset/joint_interpolation.hpp"
#include "samfov/mission/closed_loop_runner.hpp"
#include "samfov/mission/loop_setup.hpp"
#include "samfov/mission/mission_runner.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_mount.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;
using dataset::Dataset;

std::string outDir(const std::string& name) {
  const std::string dir = std::string(SAMFOV_BINARY_DIR) + "/test_recording/" + name;
  fs::remove_all(dir);
  return dir;
}

double angleBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

/// Checks that hold for any recording of a loop at `rate_hz` over [0, duration_s).
void checkRecording(const Dataset& ds, double duration_s, double rate_hz, const RobotModel& model,
                    const Eigen::Vector3d& p_W_S) {
  for (const dataset::DatasetIssue& issue : ds.issues) {
    ADD_FAILURE() << dataset::toString(issue.reason) << ": " << issue.file << ": " << issue.detail;
  }
  ASSERT_EQ(ds.cameras.size(), 2u);
  const Scene scene = loadScene(defaultScenePath());
  RobotData data;
  for (const dataset::CameraStream& cam : ds.cameras) {
    SCOPED_TRACE(cam.name);
    // Frames: duration x rate, at the camera period, from the recording epoch.
    const double expected = duration_s * rate_hz;
    EXPECT_LE(std::abs(static_cast<double>(cam.frames.size()) - expected), 1.0)
        << cam.frames.size() << " frames, expected " << expected;
    ASSERT_FALSE(cam.frames.empty());
    EXPECT_EQ(cam.frames.front().timestamp_ns, dataset::kRecordingEpochNs);
    for (std::size_t i = 1; i < cam.frames.size(); ++i) {
      const std::int64_t step = cam.frames[i].timestamp_ns - cam.frames[i - 1].timestamp_ns;
      EXPECT_GT(step, 0);
      EXPECT_NEAR(step * 1e-9, 1.0 / rate_hz, 1.1e-3);  // whole control periods of 1 ms
    }
    ASSERT_TRUE(cam.sensor.has_value());
    EXPECT_NEAR(cam.sensor->rate_hz, rate_hz, 1e-9);
    ASSERT_TRUE(cam.sensor->T_BS_true.has_value());
    // The joints at each image's timestamp and the true extrinsics give the pose the loop
    // rendered from (the ground truth's T_W_C), the tilt applied about the suspension point.
    CameraModel true_cam = cam.sensor->camera;
    true_cam.T_mount_C = *cam.sensor->T_BS_true;
    std::size_t g = 0;
    for (const dataset::Frame& frame : cam.frames) {
      dataset::JointSample joints;
      ASSERT_EQ(dataset::interpolateJoints(ds.joints, frame.timestamp_ns, &joints),
                dataset::JointLookup::kOk);
      while (g < ds.groundtruth.size() && ds.groundtruth[g].timestamp_ns < frame.timestamp_ns) ++g;
      ASSERT_LT(g, ds.groundtruth.size());
      const dataset::GroundTruthSample& truth = ds.groundtruth[g];
      ASSERT_EQ(truth.timestamp_ns, frame.timestamp_ns);
      ASSERT_EQ(truth.T_W_C.count(cam.name), 1u);
      const Eigen::Isometry3d T_W_C =
          mission::tiltTransform(truth.platform_roll, truth.platform_pitch, p_W_S) *
          cameraPoseInWorld(model, data, joints.q, true_cam);
      const Eigen::Isometry3d& T_loop = truth.T_W_C.at(cam.name);
      // Measured q (20-bit encoders) against the truth: micro-radians.
      EXPECT_LT((T_W_C.translation() - T_loop.translation()).norm(), 5e-5);
      EXPECT_LT(angleBetween(T_W_C, T_loop), 5e-5);
      EXPECT_TRUE(truth.T_W_O.isApprox(scene.T_W_O, 1e-12));
      EXPECT_TRUE(truth.T_W_H.isApprox(scene.T_W_H(), 1e-12));
    }
  }
  // Joints at 1 kHz over the run.
  EXPECT_NEAR(static_cast<double>(ds.joints.size()), duration_s * 1000.0, 1.0);
  EXPECT_TRUE(ds.has_joint_rates);
}

/// samfov's own AprilTag pipeline on a recorded cam0 image, with sensor.yaml's camera and the
/// joints at its timestamp, puts the box where the ground truth has it.
void checkBoxFromImage(const Dataset& ds, std::size_t frame_index, const RobotModel& model,
                       const Eigen::Vector3d& p_W_S) {
  const dataset::CameraStream& cam0 = *ds.camera("cam0");
  const dataset::Frame& frame = cam0.frames.at(frame_index);
  const dataset::FrameImage image = dataset::loadFrameImage(frame);
  ASSERT_TRUE(image.ok) << image.detail;
  const Scene scene = loadScene(defaultScenePath());
  AprilTagParams params;
  params.family = scene.family;
  AprilTagDetector detector(params);
  const std::vector<TagDetection> tags = detector.detect(image.image.view());
  const BoxPose box = estimateBoxPose(cam0.sensor->camera, scene, tags);
  ASSERT_EQ(box.status, BoxPoseStatus::kOk) << tags.size() << " tags";
  dataset::JointSample joints;
  ASSERT_EQ(dataset::interpolateJoints(ds.joints, frame.timestamp_ns, &joints),
            dataset::JointLookup::kOk);
  RobotData data;
  const auto it = std::find_if(ds.groundtruth.begin(), ds.groundtruth.end(),
                               [&](const auto& g) { return g.timestamp_ns == frame.timestamp_ns; });
  ASSERT_NE(it, ds.groundtruth.end());
  const Eigen::Isometry3d T_W_C =
      mission::tiltTransform(it->platform_roll, it->platform_pitch, p_W_S) *
      cameraPoseInWorld(model, data, joints.q, cam0.sensor->camera);
  const Eigen::Vector3d p_W_O = (T_W_C * box.T_C_O).translation();
  EXPECT_LT((p_W_O - it->T_W_O.translation()).norm(), 0.005)
      << "box at " << p_W_O.transpose() << ", truth " << it->T_W_O.translation().transpose();
}

TEST(DatasetRecording, SimRecordingReadsBackConsistently) {
  mission::Scenario scenario = mission::loadScenario(std::string(SAMFOV_SOURCE_DIR) +
                                                     "/datasets/scenarios/fig3_torque.yaml");
  scenario.duration_s = 0.6;
  scenario.yaw_step_at_s = 0.1;
  mission::RunOptions run;
  run.record.record.dir = outDir("sim");
  run.record.record.png_compression = 1;
  const mission::RunResult result = mission::runScenario(scenario, run);
  ASSERT_FALSE(result.notes.empty());
  EXPECT_NE(result.notes.back().find("recorded"), std::string::npos) << result.notes.back();
  std::printf("%s\n", result.notes.back().c_str());
  const Dataset ds = dataset::loadDataset(run.record.record.dir);
  const RobotModel model = loadUrdf(defaultUrdfPath());
  BulletSimulator sim(model, mission::simParams(scenario));
  sim.reset(scenario.initial_q);
  checkRecording(ds, scenario.duration_s, 30.0, model, sim.suspensionPoint());
  // The platform is suspended: the truth's tilt is recorded, and differs from 0.
  EXPECT_GT(std::abs(ds.groundtruth.front().platform_pitch), 1e-4);
  EXPECT_TRUE(ds.has_imu);
  checkBoxFromImage(ds, 0, model, sim.suspensionPoint());
  // Every recorded image decodes to the camera's resolution.
  for (const dataset::CameraStream& cam : ds.cameras) {
    const dataset::FrameImage img = dataset::loadFrameImage(cam.frames.back());
    ASSERT_TRUE(img.ok) << img.detail;
    EXPECT_EQ(img.image.width, cam.sensor->camera.width);
    EXPECT_EQ(img.image.height, cam.sensor->camera.height);
  }
}

TEST(DatasetRecording, SimRecordEveryDecimatesTheImagesOnly) {
  mission::Scenario scenario = mission::loadScenario(std::string(SAMFOV_SOURCE_DIR) +
                                                     "/datasets/scenarios/fig3_torque.yaml");
  scenario.duration_s = 0.4;
  mission::RunOptions run;
  run.record.record.dir = outDir("sim_every");
  run.record.record.image_every = 4;
  run.record.record.joint_every = 10;
  run.record.record.png_compression = 1;
  mission::runScenario(scenario, run);
  const Dataset ds = dataset::loadDataset(run.record.record.dir);
  EXPECT_TRUE(ds.issues.empty());
  ASSERT_EQ(ds.cameras.size(), 2u);
  // Exposures 0, 4, 8, 12 of the 30 Hz loop (t = 0, 133, 267, 400 ms; 400 ms is past the end).
  EXPECT_EQ(ds.cameras[0].frames.size(), 3u);
  EXPECT_NEAR(ds.cameras[0].sensor->rate_hz, 7.5, 1e-12);
  EXPECT_EQ(ds.joints.size(), 40u);
  EXPECT_EQ(ds.joints[1].timestamp_ns - ds.joints[0].timestamp_ns, 10000000);
  EXPECT_EQ(ds.groundtruth.size(), 3u);
}

TEST(DatasetRecording, MissionRecordingReadsBackAndDoesNotChangeTheRun) {
  mission::MissionSpec spec =
      mission::loadMission(std::string(SAMFOV_SOURCE_DIR) + "/datasets/missions/peg_in_hole.yaml");
  spec.timeout_s = 0.3;  // the loop runs timeout + 2 s: 2.3 s with the cameras at 30 Hz
  spec.video = false;
  mission::MissionRunOptions plain;
  const mission::MissionResult a = mission::runMission(spec, plain);
  mission::MissionRunOptions recorded;
  recorded.record.dir = outDir("mission");
  recorded.record.png_compression = 1;
  const mission::MissionResult b = mission::runMission(spec, recorded);
  std::printf("%s\n", b.notes.back().c_str());
  // The same run: the recorder only reads the loop's images and states.
  EXPECT_EQ(a.camera_frames, b.camera_frames);
  EXPECT_EQ(a.final_state, b.final_state);
  EXPECT_EQ(a.final_yaw_rad, b.final_yaw_rad);
  EXPECT_EQ(a.events.size(), b.events.size());
  const Dataset ds = dataset::loadDataset(recorded.record.dir);
  const RobotModel model = loadUrdf(defaultUrdfPath());
  BulletSimulator sim(model, mission::simParams(spec.robot));
  sim.reset(spec.robot.initial_q);
  checkRecording(ds, b.sim_time_s, spec.camera_rate_hz, model, sim.suspensionPoint());
  // sensor.yaml: T_BS is the camera file the mission's perception reads (no calibration
  // error in this mission), the intrinsics are the file's.
  const CameraModel cam0 = loadCameraCalibration(spec.cam0.calibration_path);
  EXPECT_TRUE(ds.camera("cam0")->sensor->camera.T_mount_C.isApprox(cam0.T_mount_C, 1e-12));
  EXPECT_EQ(ds.camera("cam0")->sensor->camera.fx, cam0.fx);
  checkBoxFromImage(ds, 3, model, sim.suspensionPoint());
}

}  // namespace
}  // namespace samfov
