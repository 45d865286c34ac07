#pragma once
// What samfov's own perception makes of cam0's rendered view at a configuration: tags detected,
// the box pose, and whether the hole is found where it truly is.
#include <set>

#include "fov_test_util.hpp"
#include "samfov/model/inverse_kinematics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/perception/hole_detector.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov::test {

struct DetectedView {
  std::set<int> tags;
  bool hole_found = false;     // found within 1 cm of the true hole centre
  bool hole_spurious = false;  // "found", but elsewhere
  RenderResult render;
};

inline DetectedView detectInRender(const Scene& scene, const VectorN& q,
                                   const RobotModel& model = samModel()) {
  const CameraModel cam = cam0();
  RobotData data;
  const Eigen::Isometry3d T_W_C = cameraPoseInWorld(model, data, q, cam);
  const SceneRenderer renderer(model, scene);
  RenderOptions options;
  options.noise_std = 2.0;
  DetectedView out;
  out.render = renderer.render(cam, T_W_C, q, options);
  const GrayImageView view{out.render.gray.data(), out.render.width, out.render.height,
                           out.render.width};
  AprilTagDetector detector(AprilTagParams{});
  const std::vector<TagDetection> tags = detector.detect(view);
  for (const TagDetection& t : tags) out.tags.insert(t.id);
  const BoxPose box = estimateBoxPose(cam, scene, tags);
  const HoleDetection hole = detectHole(cam, scene, view, &box);
  if (hole.found) {
    const double error = (T_W_C * hole.center_C - scene.T_W_H().translation()).norm();
    (error < 0.01 ? out.hole_found : out.hole_spurious) = true;
  }
  return out;
}

/// A start configuration with the peg vertical, `height` above the scene's hole, base at yaw.
inline VectorN startAboveHole(const Scene& scene, double yaw, double height = 0.07) {
  const RobotModel& model = samModel();
  RobotData data;
  forwardKinematics(model, data, startQ());
  Eigen::Isometry3d T = framePose(model, data, model.ee_frame);
  T.translation() = scene.T_W_H().translation() + Eigen::Vector3d(0, 0, height);
  VectorN q0 = startQ();
  q0[0] = yaw;
  IkOptions options;
  options.locked[0] = true;
  options.preferred_q = q0;
  options.posture_gain = 0.1;
  const IkResult ik = solveFramePoseIk(model, data, model.ee_frame, T, q0, options);
  return ik.q;
}

}  // namespace samfov::test
