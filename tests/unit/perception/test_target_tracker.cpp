// World-frame tracker: exposure-time joint interpolation under latency, FK + extrinsics fusion of
// cam0 and cam1, outlier gating, re-initialisation, confidence and the lost timeout; the hole
// axis filtered and gated like the box orientation; the camera mount lookup.
#include <gtest/gtest.h>

#include <random>

#include "samfov/core/error.hpp"
#include "samfov/core/rotation.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/perception/target_tracker.hpp"

namespace samfov {
namespace {

struct Fixture {
  RobotModel model = loadUrdf(defaultUrdfPath());
  Scene scene = loadScene(defaultScenePath());
  CameraModel cam0 = loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
  CameraModel cam1 = loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam1.yaml");
  RobotData data;

  // A moving robot: base yaw at 20 deg/s, the arm swinging slowly.
  VectorN q(double t) const {
    VectorN q = VectorN::Zero();
    q << 0.3 + 20.0 * M_PI / 180.0 * t, 0.2 + 0.1 * std::sin(t), 0.6, 0.0, -1.2 + 0.1 * std::cos(t),
        0.0, 0.8, 0.1;
    return q;
  }
  Eigen::Isometry3d cameraPose(int index, double t) {
    return cameraPoseInWorld(model, data, q(t), index == 0 ? cam0 : cam1);
  }
  /// A camera measurement of the true box, with noise, at exposure time t.
  CameraFrame frame(int index, double t, std::mt19937& rng, double noise_m = 0.0005) {
    std::normal_distribution<double> n(0.0, noise_m);
    CameraFrame f;
    f.camera_index = index;
    f.exposure_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    f.box.status = BoxPoseStatus::kOk;
    f.box.T_C_O = cameraPose(index, t).inverse() * scene.T_W_O;
    f.box.T_C_O.translation() += Eigen::Vector3d(n(rng), n(rng), n(rng));
    f.box.covariance.setZero();
    f.box.covariance.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * noise_m * noise_m;
    f.box.covariance.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * 1e-6;
    f.hole.found = true;
    f.hole.method = HoleMethod::kPredictedRoi;
    const Eigen::Isometry3d T_C_H = f.box.T_C_O * scene.T_O_H();
    f.hole.center_C = T_C_H.translation();
    f.hole.axis_C = T_C_H.linear().col(2);
    return f;
  }
};

TEST(TargetTracker, InterpolatesJointStatesAtTheExposureTimeUnderLatency) {
  Fixture fx;
  TargetTracker tracker(fx.model, {fx.cam0, fx.cam1});
  std::mt19937 rng(3);
  const double latency = 0.033, dt_joint = 0.001, frame_period = 1.0 / 30.0;
  double next_frame = 0.1;
  double worst_late = 0.0;
  for (double t = 0.0; t < 2.0; t += dt_joint) {
    tracker.addJointState(static_cast<std::int64_t>(std::llround(t * 1e9)), fx.q(t));
    // A frame exposed at `next_frame` arrives `latency` later.
    if (t >= next_frame + latency) {
      const CameraFrame f = fx.frame(0, next_frame, rng);
      EXPECT_EQ(tracker.addFrame(f).first, FrameResult::kAccepted);
      // Peer: the pose a tracker that ignored the exposure time would compute.
      const Eigen::Isometry3d wrong = fx.cameraPose(0, t) * f.box.T_C_O;
      worst_late =
          std::max(worst_late, (wrong.translation() - fx.scene.T_W_O.translation()).norm());
      next_frame += frame_period;
    }
  }
  const TargetEstimate box = tracker.box(static_cast<std::int64_t>(2.0e9));
  EXPECT_EQ(box.status, TargetStatus::kTracking);
  const double err = (box.T_W.translation() - fx.scene.T_W_O.translation()).norm();
  const double rot_err = rotationAngle(box.T_W.linear().transpose() * fx.scene.T_W_O.linear());
  EXPECT_LT(err, 0.0005);
  EXPECT_LT(rot_err, 0.1 * M_PI / 180);
  // 33 ms at 20 deg/s: the stamp matters (about 5 mm at the default box, far above the error).
  EXPECT_GT(worst_late, 0.003);
  EXPECT_GT(worst_late, 10.0 * err);
  EXPECT_GT(box.confidence, 0.9);
  const TargetEstimate hole = tracker.hole(static_cast<std::int64_t>(2.0e9));
  EXPECT_LT((hole.T_W.translation() - fx.scene.T_W_H().translation()).norm(), 0.001);
  EXPECT_LT(
      std::acos(std::min(1.0, hole.T_W.linear().col(2).dot(fx.scene.T_W_H().linear().col(2)))),
      0.01);
  std::printf(
      "[tracker] box error %.3f mm %.4f deg after 2 s; using arrival instead of exposure time: up "
      "to %.2f mm\n",
      1e3 * err, rot_err * 180 / M_PI, 1e3 * worst_late);

  // Interpolation is linear between samples.
  VectorN q;
  ASSERT_TRUE(tracker.jointStateAt(static_cast<std::int64_t>(1.0005e9), &q));
  EXPECT_LT((q - 0.5 * (fx.q(1.0) + fx.q(1.001))).norm(), 1e-6);
  EXPECT_FALSE(tracker.jointStateAt(static_cast<std::int64_t>(5e9), &q));
}

TEST(TargetTracker, FusesBothCamerasAndRejectsOutliers) {
  Fixture fx;
  TargetTracker tracker(fx.model, {fx.cam0, fx.cam1});
  std::mt19937 rng(4);
  for (double t = 0.0; t <= 1.0 + 1e-9; t += 0.001)
    tracker.addJointState(static_cast<std::int64_t>(std::llround(t * 1e9)), fx.q(t));
  int accepted = 0;
  for (int i = 0; i < 20; ++i) {
    const auto r = tracker.addFrame(fx.frame(i % 2, 0.1 + 0.02 * i, rng));
    accepted += r.first == FrameResult::kAccepted;
  }
  EXPECT_EQ(accepted, 20);  // cam0 and cam1 agree through FK and their extrinsics
  // Queried at the same time as after the outlier (the fused estimate's weights age).
  const Eigen::Vector3d before = tracker.box(static_cast<std::int64_t>(0.55e9)).T_W.translation();

  CameraFrame outlier = fx.frame(0, 0.55, rng);
  outlier.box.T_C_O.translation() += Eigen::Vector3d(0.10, 0.0, 0.0);
  EXPECT_EQ(tracker.addFrame(outlier).first, FrameResult::kRejectedOutlier);
  const TargetEstimate after = tracker.box(static_cast<std::int64_t>(0.55e9));
  EXPECT_LT((after.T_W.translation() - before).norm(), 1e-9);
  EXPECT_EQ(after.rejected, 1);

  // The box really moved: after a few consistent "outliers" the track restarts there.
  bool reinitialised = false;
  for (int i = 0; i < 5; ++i) {
    CameraFrame moved = fx.frame(1, 0.6 + 0.02 * i, rng);
    const Eigen::Isometry3d T_W_C = fx.cameraPose(1, 0.6 + 0.02 * i);
    moved.box.T_C_O = T_W_C.inverse() * Eigen::Translation3d(0.2, 0.0, 0.0) * fx.scene.T_W_O;
    reinitialised |= tracker.addFrame(moved).first == FrameResult::kReinitialised;
  }
  EXPECT_TRUE(reinitialised);
  EXPECT_NEAR((tracker.box(static_cast<std::int64_t>(0.7e9)).T_W.translation() -
               fx.scene.T_W_O.translation())
                  .x(),
              0.2, 0.003);

  // Confidence decays with age; lost after the timeout.
  const double c1 = tracker.box(static_cast<std::int64_t>(0.7e9)).confidence;
  const double c2 = tracker.box(static_cast<std::int64_t>(1.2e9)).confidence;
  EXPECT_GT(c1, c2);
  EXPECT_EQ(tracker.box(static_cast<std::int64_t>(2.0e9)).status, TargetStatus::kLost);
  EXPECT_EQ(tracker.box(static_cast<std::int64_t>(2.0e9)).confidence, 0.0);

  // No joint state at the exposure time: the frame is refused, not fused with a guess.
  CameraFrame future = fx.frame(0, 0.5, rng);
  future.exposure_ns = static_cast<std::int64_t>(3e9);
  EXPECT_EQ(tracker.addFrame(future).first, FrameResult::kNoJointState);
  CameraFrame empty;
  empty.exposure_ns = static_cast<std::int64_t>(0.5e9);
  EXPECT_EQ(tracker.addFrame(empty).first, FrameResult::kNoMeasurement);
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(TargetTracker, FollowsARotatingHoleAxisAndRejectsAnOutlierAxis) {
  Fixture fx;
  TargetTracker tracker(fx.model, {fx.cam0, fx.cam1});
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.0005);
  for (double t = 0.0; t <= 4.5 + 1e-9; t += 0.002)  // 500 Hz: all of it fits the buffer
    tracker.addJointState(static_cast<std::int64_t>(std::llround(t * 1e9)), fx.q(t));
  // The hole axis turns at 3 deg/s about the world x axis through the (fixed) mouth centre.
  const double rate = 3.0 * M_PI / 180.0;
  const Eigen::Vector3d center_W = fx.scene.T_W_H().translation();
  const Eigen::Vector3d axis0_W = fx.scene.T_W_H().linear().col(2);
  auto trueAxis = [&](double time) {
    return Eigen::Vector3d(Eigen::AngleAxisd(rate * time, Eigen::Vector3d::UnitX()) * axis0_W);
  };
  auto holeFrame = [&](int index, double time, const Eigen::Vector3d& axis_W, bool ambiguous) {
    const Eigen::Isometry3d T_C_W = fx.cameraPose(index, time).inverse();
    CameraFrame f;
    f.camera_index = index;
    f.exposure_ns = static_cast<std::int64_t>(std::llround(time * 1e9));
    f.box.status = BoxPoseStatus::kNoTags;
    f.hole.found = true;
    f.hole.method = HoleMethod::kPredictedRoi;
    f.hole.center_C = T_C_W * center_W + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    f.hole.axis_C = T_C_W.linear() * axis_W;
    f.hole.axis_ambiguous = ambiguous;
    return f;
  };
  int accepted = 0, frames = 0;
  double t = 0.1;
  double worst_last_second = 0.0;
  for (; t < 4.0; t += 1.0 / 30.0, ++frames) {
    accepted += tracker.addFrame(holeFrame(frames % 2, t, trueAxis(t), false)).second ==
                FrameResult::kAccepted;
    const TargetEstimate hole = tracker.hole(static_cast<std::int64_t>(std::llround(t * 1e9)));
    if (t > 3.0)
      worst_last_second =
          std::max(worst_last_second, angleBetween(hole.T_W.linear().col(2), trueAxis(t)));
  }
  EXPECT_EQ(accepted, frames);  // a smoothly turning axis is never an outlier
  const std::int64_t now = static_cast<std::int64_t>(std::llround(t * 1e9));
  const TargetEstimate hole = tracker.hole(now);
  const double turned = angleBetween(axis0_W, trueAxis(t));  // what a frozen axis would miss by
  EXPECT_GT(turned, 10.0 * M_PI / 180.0);
  EXPECT_LT(worst_last_second, 2.5 * M_PI / 180.0);
  EXPECT_LT((hole.T_W.translation() - center_W).norm(), 0.001);
  EXPECT_NEAR(hole.T_W.linear().determinant(), 1.0, 1e-9);
  std::printf(
      "[tracker] hole axis turning %.1f deg/s: lag at most %.2f deg over the last second "
      "(a frozen axis: %.1f deg)\n",
      rate * 180 / M_PI, worst_last_second * 180 / M_PI, turned * 180 / M_PI);

  // An axis 30 deg off (at the right place) is an outlier and changes nothing.
  const Eigen::Vector3d off_W =
      Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()) * hole.T_W.linear().col(2);
  EXPECT_EQ(tracker.addFrame(holeFrame(0, t, off_W, false)).second, FrameResult::kRejectedOutlier);
  const TargetEstimate after = tracker.hole(now);
  EXPECT_EQ(after.rejected, hole.rejected + 1);
  EXPECT_LT((after.T_W.linear() - hole.T_W.linear()).norm(), 1e-12);
  EXPECT_LT((after.T_W.translation() - hole.T_W.translation()).norm(), 1e-12);
  // The same axis flagged ambiguous: the position is fused, the axis is not (cam1's own track).
  const TargetEstimate cam1_before = tracker.hole(now, 1);
  EXPECT_EQ(tracker.addFrame(holeFrame(1, t, off_W, true)).second, FrameResult::kAccepted);
  EXPECT_LT((tracker.hole(now, 1).T_W.linear() - cam1_before.T_W.linear()).norm(), 1e-12);
  EXPECT_EQ(tracker.hole(now, 1).accepted, cam1_before.accepted + 1);
}

/// A frame of the fixture whose hole measurement is displaced by `offset_W` (world frame).
CameraFrame displacedHole(Fixture& fx, int index, double t, std::mt19937& rng,
                          const Eigen::Vector3d& offset_W) {
  CameraFrame f = fx.frame(index, t, rng);
  f.hole.center_C += fx.cameraPose(index, t).linear().transpose() * offset_W;
  return f;
}

TEST(TargetTracker, HoleInconsistentWithTheTrackedBoxNeverStartsTheTrack) {
  Fixture fx;
  TargetTracker tracker(fx.model, {fx.cam0, fx.cam1}, fx.scene);
  std::mt19937 rng(6);
  for (double t = 0.0; t <= 2.0 + 1e-9; t += 0.002)
    tracker.addJointState(static_cast<std::int64_t>(std::llround(t * 1e9)), fx.q(t));
  // The first frame starts the box; its hole, 5 cm off the box's hole, is not the hole.
  const Eigen::Vector3d off(0.05, 0.0, 0.0);
  auto r = tracker.addFrame(displacedHole(fx, 0, 0.1, rng, off));
  EXPECT_EQ(r.first, FrameResult::kAccepted);
  EXPECT_EQ(r.second, FrameResult::kRejectedInconsistent);
  EXPECT_STREQ(toString(r.second), "rejected_inconsistent");
  EXPECT_EQ(tracker.hole(static_cast<std::int64_t>(0.1e9)).status, TargetStatus::kUnknown);
  EXPECT_EQ(tracker.hole(static_cast<std::int64_t>(0.1e9)).rejected_inconsistent, 1);
  // Just inside the gate (8 mm plus 3 sigma of the box) is consistent: it starts the track.
  r = tracker.addFrame(displacedHole(fx, 1, 0.12, rng, Eigen::Vector3d(0.0, 0.006, 0.0)));
  EXPECT_EQ(r.second, FrameResult::kAccepted);
  for (int i = 0; i < 10; ++i) tracker.addFrame(fx.frame(i % 2, 0.14 + 0.02 * i, rng));
  const TargetEstimate tracked = tracker.hole(static_cast<std::int64_t>(0.5e9));
  ASSERT_EQ(tracked.status, TargetStatus::kTracking);
  // More consecutive inconsistent measurements than reinit_after_outliers: never re-initialised.
  for (int i = 0; i < 8; ++i) {
    r = tracker.addFrame(displacedHole(fx, i % 2, 0.34 + 0.02 * i, rng, off));
    EXPECT_EQ(r.second, FrameResult::kRejectedInconsistent) << i;
  }
  const TargetEstimate after = tracker.hole(static_cast<std::int64_t>(0.5e9));
  EXPECT_EQ(after.status, TargetStatus::kTracking);
  EXPECT_LT((after.T_W.translation() - tracked.T_W.translation()).norm(), 1e-12);
  EXPECT_LT((after.T_W.translation() - fx.scene.T_W_H().translation()).norm(), 0.004);
  EXPECT_EQ(after.rejected_inconsistent, 9);
  EXPECT_EQ(after.rejected, tracked.rejected);  // not counted as ordinary outliers
  // The right place with an axis 30 deg off the box's: inconsistent too.
  CameraFrame tilted = fx.frame(0, 0.52, rng);
  tilted.hole.axis_C =
      Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()) * tilted.hole.axis_C;
  EXPECT_EQ(tracker.addFrame(tilted).second, FrameResult::kRejectedInconsistent);
  // ... unless the axis is ambiguous (then only the position is compared).
  tilted.hole.axis_ambiguous = true;
  tilted.exposure_ns += 20'000'000;
  EXPECT_EQ(tracker.addFrame(tilted).second, FrameResult::kAccepted);
}

TEST(TargetTracker, AHoleTrackThatDisagreesWithTheBoxIsDropped) {
  Fixture fx;
  TargetTracker tracker(fx.model, {fx.cam0, fx.cam1}, fx.scene);
  std::mt19937 rng(7);
  for (double t = 0.0; t <= 2.0 + 1e-9; t += 0.002)
    tracker.addJointState(static_cast<std::int64_t>(std::llround(t * 1e9)), fx.q(t));
  // No box yet: a wrong hole cannot be checked and starts the hole track.
  const Eigen::Vector3d off(0.0, 0.05, 0.0);
  for (int i = 0; i < 3; ++i) {
    CameraFrame f = displacedHole(fx, 0, 0.1 + 0.02 * i, rng, off);
    f.box.status = BoxPoseStatus::kNoTags;
    EXPECT_EQ(tracker.addFrame(f).second, FrameResult::kAccepted);
  }
  EXPECT_EQ(tracker.hole(static_cast<std::int64_t>(0.14e9)).status, TargetStatus::kTracking);
  // The box is seen (no hole in that frame): the hole track is dropped.
  CameraFrame box_only = fx.frame(1, 0.16, rng);
  box_only.hole = HoleDetection{};
  tracker.addFrame(box_only);
  const TargetEstimate dropped = tracker.hole(static_cast<std::int64_t>(0.16e9));
  EXPECT_EQ(dropped.status, TargetStatus::kLost);
  EXPECT_EQ(dropped.confidence, 0.0);
  // The next consistent hole starts a new track at the box's hole.
  EXPECT_EQ(tracker.addFrame(fx.frame(0, 0.18, rng)).second, FrameResult::kAccepted);
  const TargetEstimate restarted = tracker.hole(static_cast<std::int64_t>(0.18e9));
  EXPECT_EQ(restarted.status, TargetStatus::kTracking);
  EXPECT_LT((restarted.T_W.translation() - fx.scene.T_W_H().translation()).norm(), 0.004);
}

TEST(TargetTracker, WithoutTheHolePlaceTheHoleIsNotGatedOnTheBox) {
  Fixture fx;
  TargetTracker tracker(fx.model, {fx.cam0, fx.cam1});  // as before: no T_O_H
  std::mt19937 rng(8);
  for (double t = 0.0; t <= 1.0 + 1e-9; t += 0.002)
    tracker.addJointState(static_cast<std::int64_t>(std::llround(t * 1e9)), fx.q(t));
  EXPECT_EQ(tracker.addFrame(displacedHole(fx, 0, 0.1, rng, Eigen::Vector3d(0.05, 0, 0))).second,
            FrameResult::kAccepted);
  // The constructor with the scene sets T_O_H; an explicit one in the options is kept.
  TargetTrackerOptions options;
  options.T_O_H = Eigen::Isometry3d(Eigen::Translation3d(0.05, 0.0, 0.0));
  TargetTracker shifted(fx.model, {fx.cam0, fx.cam1}, fx.scene, options);
  for (double t = 0.0; t <= 1.0 + 1e-9; t += 0.002)
    shifted.addJointState(static_cast<std::int64_t>(std::llround(t * 1e9)), fx.q(t));
  EXPECT_EQ(shifted.addFrame(fx.frame(0, 0.1, rng)).second, FrameResult::kRejectedInconsistent);
  EXPECT_EQ(shifted.addFrame(displacedHole(fx, 0, 0.12, rng, Eigen::Vector3d(0.05, 0, 0))).second,
            FrameResult::kAccepted);
}

/// cam0 on the platform, and a close camera on the flange, its optical axis down the hole axis
/// 0.25 m above the mouth; the robot still. measure() gives a camera's view of the box (with
/// tags) and the hole displaced by offset_W in W, with 0.5 mm of noise.
struct CloseCameraViews {
  Fixture fx;
  VectorN q = fx.q(0.0);
  CameraModel close = fx.cam1;
  Eigen::Isometry3d T_W_H = fx.scene.T_W_H();
  std::mt19937 rng{9};
  std::normal_distribution<double> noise{0.0, 0.0005};

  CloseCameraViews() {
    forwardKinematics(fx.model, fx.data, q);
    Eigen::Isometry3d T_W_Cc = T_W_H;
    T_W_Cc.linear() = T_W_H.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
    T_W_Cc.translation() += 0.25 * T_W_H.linear().col(2);
    close.T_mount_C = framePose(fx.model, fx.data, fx.model.flange_frame).inverse() * T_W_Cc;
  }
  void addJointStates(TargetTracker& tracker, double until_s) const {
    for (double t = 0.0; t <= until_s + 1e-9; t += 0.002)
      tracker.addJointState(static_cast<std::int64_t>(std::llround(t * 1e9)), q);
  }
  CameraFrame measure(int index, double t, const Eigen::Vector3d& offset_W, bool tags) {
    const Eigen::Isometry3d T_W_C =
        cameraPoseInWorld(fx.model, fx.data, q, index ? close : fx.cam0);
    CameraFrame f;
    f.camera_index = index;
    f.exposure_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
    if (tags) {
      f.box.status = BoxPoseStatus::kOk;
      f.box.T_C_O = T_W_C.inverse() * Eigen::Translation3d(offset_W + n) * fx.scene.T_W_O;
      f.box.covariance.setZero();
      f.box.covariance.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * 2.5e-7;
      f.box.covariance.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * 1e-6;
    }
    const Eigen::Isometry3d T_C_H = T_W_C.inverse() * Eigen::Translation3d(offset_W + n) * T_W_H;
    f.hole.found = true;
    f.hole.method = HoleMethod::kPredictedRoi;
    f.hole.center_C = T_C_H.translation();
    f.hole.axis_C = T_C_H.linear().col(2);
    return f;
  }
};

// cam0's extrinsics are off (a 10 mm bias at the box, the same in every frame); a flange camera
// 0.25 m above the hole is right. Averaging 100 cam0 frames from 1.3 m cannot remove the bias;
// weighting each camera's track by its covariance plus the systematic part at its range lets
// 10 close frames dominate. The bias is within both calibrations' error: no calibration fault.
TEST(TargetTracker, ACloseCameraOutweighsManyFramesOfAFarBiasedOne) {
  CloseCameraViews v;
  Fixture& fx = v.fx;
  const Eigen::Isometry3d& T_W_H = v.T_W_H;
  TargetTracker tracker(fx.model, {fx.cam0, v.close}, fx.scene);
  v.addJointStates(tracker, 6.0);
  const Eigen::Vector3d bias_W(0.008, -0.006, 0.0);
  auto measure = [&](int index, double t, const Eigen::Vector3d& offset_W, bool tags) {
    return v.measure(index, t, offset_W, tags);
  };
  double t = 0.1;
  for (int i = 0; i < 100; ++i, t += 1.0 / 30.0) tracker.addFrame(measure(0, t, bias_W, true));
  const std::int64_t t0_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
  const double cam0_only = (tracker.hole(t0_ns).T_W.translation() - T_W_H.translation()).norm();
  EXPECT_NEAR(cam0_only, bias_W.norm(), 0.001);
  // The fused covariance keeps the systematic part: it does not shrink with the frame count.
  const double sigma0 = std::sqrt(tracker.hole(t0_ns).position_covariance.trace() / 3.0);
  EXPECT_GT(sigma0, 0.002);
  // The close camera sees no tags: its hole, 10 mm from where cam0's box puts it, is consistent
  // once both cameras' calibration error is allowed for; the 8 mm gate alone would refuse it.
  int accepted = 0;
  for (int i = 0; i < 10; ++i, t += 1.0 / 30.0) {
    accepted += tracker.addFrame(measure(1, t, Eigen::Vector3d::Zero(), false)).second ==
                FrameResult::kAccepted;
    tracker.addFrame(measure(0, t + 0.5 / 30.0, bias_W, true));
  }
  EXPECT_EQ(accepted, 10);
  const std::int64_t t1_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
  const double fused = (tracker.hole(t1_ns).T_W.translation() - T_W_H.translation()).norm();
  // Measured 1.9 mm: cam0 at 1.3 m carries 4.9 mm of systematic error per axis, the close
  // camera 2.2 mm (plus its track's 1 mm), so it weighs about 4:1; a plain average keeps 9 mm.
  EXPECT_LT(fused, 0.25 * cam0_only);
  // Each camera's own track: cam0 keeps its bias, the close camera has none.
  EXPECT_NEAR((tracker.hole(t1_ns, 0).T_W.translation() - T_W_H.translation()).norm(),
              bias_W.norm(), 0.001);
  EXPECT_LT((tracker.hole(t1_ns, 1).T_W.translation() - T_W_H.translation()).norm(), 0.001);
  // The close camera stops seeing the hole (the peg hides it) while cam0 goes on: its timed-out
  // track still counts, its weight fading with the random walk over its age.
  for (int i = 0; i < 60; ++i, t += 1.0 / 30.0) tracker.addFrame(measure(0, t, bias_W, true));
  const std::int64_t t2_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
  EXPECT_EQ(tracker.hole(t2_ns, 1).status, TargetStatus::kLost);
  EXPECT_EQ(tracker.hole(t2_ns).status, TargetStatus::kTracking);
  const double stale = (tracker.hole(t2_ns).T_W.translation() - T_W_H.translation()).norm();
  EXPECT_LT(stale, 0.3 * cam0_only);
  std::printf(
      "[tracker] cam0 biased 10 mm: hole error %.2f mm from cam0 alone, %.2f mm with 10 "
      "frames of a camera 0.25 m away, %.2f mm 2 s after that camera stopped\n",
      1e3 * cam0_only, 1e3 * fused, 1e3 * stale);
  EXPECT_TRUE(tracker.calibrationFaults().empty());
  EXPECT_FALSE(tracker.calibrationBroken(0));
}

// A knock on a camera's mount (issue 14: 2 cm / 2 deg) makes it self-consistent but wrong: its
// track jumps, and the other camera's view disagrees with it by the same offset frame after
// frame. The knocked camera is named, never fused again, and the fused hole follows the other.
void expectKnockedCameraIsNamed(int knocked, const Eigen::Vector3d& knock_W) {
  CloseCameraViews v;
  TargetTracker tracker(v.fx.model, {v.fx.cam0, v.close}, v.fx.scene);
  v.addJointStates(tracker, 4.0);
  const auto offset = [&](int index, bool after) {
    return after && index == knocked ? knock_W : Eigen::Vector3d::Zero();
  };
  double t = 0.1;
  for (int i = 0; i < 30; ++i, t += 1.0 / 30.0) {
    for (int c : {0, 1})
      EXPECT_EQ(tracker.addFrame(v.measure(c, t, offset(c, false), true)).first,
                FrameResult::kAccepted);
  }
  int rejected_calibration = 0, frames_to_fault = 0;
  for (int i = 0; i < 60; ++i, t += 1.0 / 30.0) {
    for (int c : {0, 1}) {
      const FrameResult r = tracker.addFrame(v.measure(c, t, offset(c, true), true)).second;
      rejected_calibration += r == FrameResult::kRejectedCalibration && c == knocked;
    }
    if (tracker.calibrationFaults().empty()) frames_to_fault = i + 1;
  }
  ASSERT_EQ(tracker.calibrationFaults().size(), 1u);
  const CalibrationFault& f = tracker.calibrationFaults().front();
  EXPECT_EQ(f.suspect, knocked);
  EXPECT_TRUE(tracker.calibrationBroken(knocked));
  EXPECT_FALSE(tracker.calibrationBroken(1 - knocked));
  EXPECT_NEAR(f.disagreement_m, knock_W.norm(), 0.003);
  // Named after the track jumped (5 outliers) and 10 disagreeing frames, with the other camera's
  // frames interleaved: well within a second at 30 Hz.
  EXPECT_LE(frames_to_fault, 16);
  EXPECT_GE(rejected_calibration, 60 - frames_to_fault - 1);
  const std::int64_t t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
  EXPECT_EQ(tracker.hole(t_ns, knocked).status, TargetStatus::kLost);
  const TargetEstimate hole = tracker.hole(t_ns);
  ASSERT_EQ(hole.status, TargetStatus::kTracking);
  const double error = (hole.T_W.translation() - v.T_W_H.translation()).norm();
  std::printf("[tracker] camera %d knocked %.0f mm: named after %d frames, hole error %.2f mm\n",
              knocked, 1e3 * knock_W.norm(), frames_to_fault, 1e3 * error);
  EXPECT_LT(error, 0.002);
}

// cam0, 1.3 m away: 2 cm and 2 deg move its view of the hole by about 60 mm.
TEST(TargetTracker, AKnockedFarCameraIsNamedAndDropped) {
  expectKnockedCameraIsNamed(0, Eigen::Vector3d(0.045, -0.035, 0.02));
}

// The close camera knocked: 2 cm / 2 deg at 0.25 m is about 29 mm, under the outlier gate, so
// its track does not jump. The range prior alone would blame cam0, whose systematic error is the
// larger; that the close camera's view moved since the two agreed names it.
TEST(TargetTracker, AKnockedCloseCameraIsNamedByItsMove) {
  expectKnockedCameraIsNamed(1, Eigen::Vector3d(0.02, 0.02, -0.005));
}

// The box really moves 60 mm where only the close camera sees it (cam0's view is blocked): the
// close camera's view moved and cam0's did not, as for a knock, but cam0 stopped seeing, so it
// is no calibration fault: the close camera re-acquires the box and the hole at the new place.
TEST(TargetTracker, ATargetMovedWhereOneCameraSeesItIsNoCalibrationFault) {
  CloseCameraViews v;
  TargetTracker tracker(v.fx.model, {v.fx.cam0, v.close}, v.fx.scene);
  v.addJointStates(tracker, 4.0);
  double t = 0.1;
  for (int i = 0; i < 30; ++i, t += 1.0 / 30.0)
    for (int c : {0, 1}) tracker.addFrame(v.measure(c, t, Eigen::Vector3d::Zero(), true));
  const Eigen::Vector3d moved(0.045, -0.035, 0.02);
  for (int i = 0; i < 30; ++i, t += 1.0 / 30.0) tracker.addFrame(v.measure(1, t, moved, true));
  EXPECT_TRUE(tracker.calibrationFaults().empty());
  EXPECT_FALSE(tracker.calibrationBroken(1));
  const std::int64_t t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
  const TargetEstimate hole = tracker.hole(t_ns);
  ASSERT_EQ(hole.status, TargetStatus::kTracking);
  EXPECT_LT((hole.T_W.translation() - (v.T_W_H.translation() + moved)).norm(), 0.002);
}

// A camera's first measurement far from the other camera's track is an outlier, not a new
// track; if it persists (the target moved), the disagreeing track is dropped.
TEST(TargetTracker, AFreshCameraTrackIsGatedOnTheOtherCameras) {
  Fixture fx;
  TargetTracker tracker(fx.model, {fx.cam0, fx.cam1});
  std::mt19937 rng(10);
  for (double t = 0.0; t <= 2.0 + 1e-9; t += 0.002)
    tracker.addJointState(static_cast<std::int64_t>(std::llround(t * 1e9)), fx.q(t));
  for (int i = 0; i < 5; ++i) tracker.addFrame(fx.frame(0, 0.1 + 0.02 * i, rng));
  auto moved = [&](double t) {
    CameraFrame f = fx.frame(1, t, rng);
    f.box.T_C_O =
        fx.cameraPose(1, t).inverse() * Eigen::Translation3d(0.0, 0.3, 0.0) * fx.scene.T_W_O;
    f.hole = HoleDetection{};
    return f;
  };
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(tracker.addFrame(moved(0.3 + 0.02 * i)).first, FrameResult::kRejectedOutlier) << i;
  EXPECT_EQ(tracker.box(static_cast<std::int64_t>(0.4e9), 1).status, TargetStatus::kUnknown);
  EXPECT_LT((tracker.box(static_cast<std::int64_t>(0.4e9)).T_W.translation() -
             fx.scene.T_W_O.translation())
                .norm(),
            0.003);
  EXPECT_EQ(tracker.addFrame(moved(0.4)).first, FrameResult::kReinitialised);
  EXPECT_EQ(tracker.box(static_cast<std::int64_t>(0.4e9), 0).status, TargetStatus::kLost);
  EXPECT_NEAR((tracker.box(static_cast<std::int64_t>(0.4e9)).T_W.translation() -
               fx.scene.T_W_O.translation())
                  .y(),
              0.3, 0.003);
}

TEST(TargetTracker, CameraMountFrameIsCheckedAtConstruction) {
  Fixture fx;
  CameraModel unmounted = fx.cam0;
  unmounted.mount_frame.clear();
  const std::vector<CameraModel> with_unmounted{fx.cam0, unmounted};
  EXPECT_THROW(TargetTracker(fx.model, with_unmounted), Error);
  CameraModel elsewhere = fx.cam1;
  elsewhere.mount_frame = "tool_tip";
  try {
    TargetTracker tracker(fx.model, {elsewhere});
    ADD_FAILURE() << "no error for mount_frame 'tool_tip'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mount_frame"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tool_tip"), std::string::npos) << e.what();
  }
  // Peer of cameraPoseInWorld: the URDF's own optical frames, which calib/cam*.yaml reproduce
  // (their extrinsics equal the joints platform->cam0_optical and flange->cam1_optical).
  RobotData data;
  const VectorN q = fx.q(0.7);
  const Eigen::Isometry3d T_W_C0 = cameraPoseInWorld(fx.model, data, q, fx.cam0);
  const Eigen::Isometry3d T_W_C1 = cameraPoseInWorld(fx.model, data, q, fx.cam1);
  forwardKinematics(fx.model, data, q);
  EXPECT_LT((T_W_C0.matrix() - framePose(fx.model, data, fx.model.cam0_frame).matrix()).norm(),
            1e-5);
  EXPECT_LT((T_W_C1.matrix() - framePose(fx.model, data, fx.model.cam1_frame).matrix()).norm(),
            1e-5);
}

}  // namespace
}  // namespace samfov
