#include "samfov/mission/camera_rig.hpp"

#include <cmath>
#include <optional>
#include <random>

#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/perception/tag_corner_refinement.hpp"

namespace samfov::mission {
namespace {

/// T_mount_C of the estimator: the truth times an error of the given size about a random axis.
Eigen::Isometry3d perturbExtrinsics(const Eigen::Isometry3d& T, const CalibrationErrorSpec& e,
                                    std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  delta.linear() = Eigen::AngleAxisd(e.rotation_deg * M_PI / 180.0, axis).toRotationMatrix();
  delta.translation() = e.translation_m * dir;
  return T * delta;
}

}  // namespace

std::vector<CameraRig> makeCameraRigs(const MissionSpec& mission, const RobotModel& truth,
                                      const Scene& scene) {
  std::mt19937_64 calib_rng(mission.seed * 7919 + 4);
  std::vector<CameraRig> rigs(2);
  for (int i = 0; i < 2; ++i) {
    CameraRig& rig = rigs[static_cast<std::size_t>(i)];
    rig.spec = i == 0 ? mission.cam0 : mission.cam1;
    rig.name = i == 0 ? "cam0" : "cam1";
    rig.truth = loadCameraCalibration(rig.spec.calibration_path);
    requireExtrinsics(rig.truth, rig.spec.calibration_path,
                      i == 0 ? "the mission's cam0" : "the mission's cam1",
                      i == 0 ? "platform" : "lwr_flange");
    cameraMountFrame(truth, rig.truth);  // throws on an unknown mount
    rig.belief = rig.truth;
    rig.belief.T_mount_C =
        perturbExtrinsics(rig.truth.T_mount_C, mission.calibration_error, calib_rng);
    AprilTagParams params;
    params.family = scene.family;
    params.decimate = 2.0;
    params.refine_corners = true;
    rig.detector = std::make_unique<TrackedTagDetector>(params);
    rig.detector->detector().setLensUndistortion(lensUndistortionOf(rig.belief));
  }
  return rigs;
}

FrameFusion perceiveFrame(CameraRig& rig, int camera_index, const Scene& scene,
                          TargetTracker& tracker, const GrayImageView& image,
                          std::int64_t exposure_ns, const Eigen::Isometry3d& tilt_belief,
                          bool tilt_valid, bool fuse) {
  rig.tags = rig.detector->detect(image);
  rig.box = estimateBoxPose(rig.belief, scene, rig.tags);
  // The arm's camera pose at the exposure; the hole detector wants W's up in the camera.
  Eigen::Isometry3d T_W_C_arm;
  const bool have_pose = tracker.cameraPoseAt(camera_index, exposure_ns, &T_W_C_arm);
  std::optional<Eigen::Vector3d> up_C;
  if (have_pose) {
    up_C = (tilt_belief * T_W_C_arm).linear().transpose() * Eigen::Vector3d::UnitZ();
  }
  rig.hole = detectHole(rig.belief, scene, image, &rig.box, up_C ? &*up_C : nullptr);
  FrameFusion out;
  if (!fuse) return out;
  CameraFrame cf;
  cf.camera_index = camera_index;
  cf.exposure_ns = exposure_ns;
  cf.box = rig.box;
  cf.hole = rig.hole;
  // The tracker's kinematics is the arm's; the platform's measured tilt enters as the
  // equivalent change of the measurement in the camera frame, X_C' = T_W_C^-1 T_tilt T_W_C X_C
  // (T_W_C the untilted pose the tracker uses), so T_W_C X_C' = T_tilt T_W_C X_C.
  if (tilt_valid && have_pose) {
    const Eigen::Isometry3d X = T_W_C_arm.inverse() * tilt_belief * T_W_C_arm;
    cf.box.T_C_O = X * cf.box.T_C_O;
    cf.hole.center_C = X * cf.hole.center_C;
    cf.hole.axis_C = X.linear() * cf.hole.axis_C;
  }
  out.fused = true;
  out.results = tracker.addFrame(cf);
  out.hole_accepted = out.results.second == FrameResult::kAccepted ||
                      out.results.second == FrameResult::kReinitialised;
  return out;
}

std::vector<Eigen::Vector2d> ellipsePoints(const ImageEllipse& e) {
  std::vector<Eigen::Vector2d> pts;
  const double c = std::cos(e.angle_rad), s = std::sin(e.angle_rad);
  for (int i = 0; i < 32; ++i) {
    const double a = 2.0 * M_PI * i / 32.0;
    const double x = 0.5 * e.major_px * std::cos(a), y = 0.5 * e.minor_px * std::sin(a);
    pts.emplace_back(e.center.x() + c * x - s * y, e.center.y() + s * x + c * y);
  }
  return pts;
}

std::vector<Eigen::Vector2d> projectedRim(const CameraModel& cam, const Eigen::Isometry3d& T_W_C,
                                          const Eigen::Isometry3d& T_W_H, double diameter) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 32; ++i) {
    const double a = 2.0 * M_PI * i / 32.0;
    const Eigen::Vector3d p_H(0.5 * diameter * std::cos(a), 0.5 * diameter * std::sin(a), 0.0);
    Eigen::Vector2d uv;
    if (project(cam, T_W_C.inverse() * (T_W_H * p_H), &uv)) pts.push_back(uv);
  }
  return pts;
}

}  // namespace samfov::mission
