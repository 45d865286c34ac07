// No false holes (the mission acts on what perception reports: a wrong hole is worse than none).
// Rendered sequences of the default scene with the tool held over the hole: cam0 while the base
// yaws 0..120 deg (the arm reconfigured by inverse kinematics, as `samfov model --hold-ee-yaw`
// does: the forearm and the peg hide the hole up to about 50 deg), and cam1 while the tool moves
// so that the peg crosses the camera's line of sight to the hole. Every frame goes through the
// tag detector, the box pose, the hole detector and the world-frame tracker; the truth is the
// renderer's T_C_H and, for what is hidden, its labels. Counted: false holes (reported found but
// more than 10 mm from the true mouth centre) must be 0; the detection rate where the mouth is
// wholly visible stays high; hidden mouths with a box pose are reported occluded.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "samfov/model/inverse_kinematics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/box_pose.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_mount.hpp"
#include "samfov/perception/hole_detector.hpp"
#include "samfov/perception/target_tracker.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov {
namespace {

constexpr double kFalseHoleM = 0.010;   // a reported hole farther than this from the truth
constexpr double kNotTheHoleM = 0.100;  // ... and this far: something else taken for the hole
constexpr std::int64_t kFramePeriodNs = 100'000'000;

CameraModel camera(const std::string& name) {
  return loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/" + name + ".yaml");
}

/// Fraction of the mouth's edge (points just inside it and on the middle of its rim ring) that
/// the arm or the peg does not hide, from the render's labels at the true mouth; points outside
/// the image count hidden. The edge is what the detector measures.
double visibleFraction(const CameraModel& cam, const Scene& scene, const RenderResult& r) {
  const double radius = 0.5 * scene.hole_diameter_m;
  int seen = 0, total = 0;
  for (const double rho : {0.8 * radius, radius + 0.5 * scene.hole_rim_width_m}) {
    for (int i = 0; i < 48; ++i) {
      const double t = 2.0 * M_PI * i / 48;
      ++total;
      Eigen::Vector2d uv;
      if (!project(cam, r.T_C_H * Eigen::Vector3d(rho * std::cos(t), rho * std::sin(t), 0.0), &uv))
        continue;
      const int u = static_cast<int>(std::lround(uv.x())),
                v = static_cast<int>(std::lround(uv.y()));
      if (u < 0 || v < 0 || u >= r.width || v >= r.height) continue;
      const std::uint16_t label = r.labelAt(u, v);
      if (label != kLabelArm && label != kLabelPeg) ++seen;
    }
  }
  return static_cast<double>(seen) / total;
}

enum class Visibility { kVisible, kPartial, kHidden };
Visibility classify(double visible_fraction) {
  if (visible_fraction >= 0.98) return Visibility::kVisible;
  if (visible_fraction < 0.4) return Visibility::kHidden;
  return Visibility::kPartial;
}

struct Counts {
  int frames = 0, visible = 0, partial = 0, hidden = 0;
  int found = 0, false_holes = 0;
  int found_visible = 0, found_partial = 0;
  int hidden_with_box = 0, hidden_occluded = 0, hidden_found = 0;
  double worst_error_m = 0.0;

  void add(Visibility vis, const HoleDetection& hole, bool box_ok, double error_m) {
    ++frames;
    (vis == Visibility::kVisible ? visible : vis == Visibility::kPartial ? partial : hidden)++;
    if (hole.found) {
      ++found;
      worst_error_m = std::max(worst_error_m, error_m);
      if (error_m > kFalseHoleM) ++false_holes;
      if (vis == Visibility::kVisible) ++found_visible;
      if (vis == Visibility::kPartial) ++found_partial;
      if (vis == Visibility::kHidden) ++hidden_found;
    }
    if (vis == Visibility::kHidden && box_ok) {
      ++hidden_with_box;
      if (hole.status == HoleStatus::kOccluded) ++hidden_occluded;
    }
  }
  double visibleRate() const { return visible > 0 ? double(found_visible) / visible : 0.0; }
  void print(const char* name) const {
    std::printf(
        "[no false holes] %s: %d frames (%d visible, %d partly hidden, %d hidden); found %d, "
        "false %d (worst error %.2f mm); visible found %d/%d (%.0f%%), partly hidden found %d; "
        "hidden with a box pose %d, reported occluded %d; hidden found %d\n",
        name, frames, visible, partial, hidden, found, false_holes, 1e3 * worst_error_m,
        found_visible, visible, 100.0 * visibleRate(), found_partial, hidden_with_box,
        hidden_occluded, hidden_found);
  }
};

struct Pipeline {
  RobotModel model = loadUrdf(defaultUrdfPath());
  Scene scene = loadScene(defaultScenePath());
  CameraModel cam0 = camera("cam0");
  CameraModel cam1 = camera("cam1");
  SceneRenderer renderer{model, scene};
  AprilTagDetector detector{AprilTagParams{}};
  RobotData data;
  TargetTracker tracker{model, {cam0, cam1}, scene};
  /// A careless caller: it runs the whole-image search without the box pose, the tag quads or
  /// the range limit (the search that gave the false holes before), and feeds that to its own
  /// tracker with the frame's box, which must reject the holes inconsistent with the box.
  TargetTracker careless_tracker{model, {cam0, cam1}, scene};
  int careless_found = 0, careless_false = 0, careless_not_the_hole = 0;
  /// The direct search with its plausibility checks (tag quads, range, tilt), as if the frame had
  /// no box pose: it may be imprecise (range from the diameter) but never something else.
  int checked_found = 0, checked_not_the_hole = 0;
  std::int64_t t_ns = 0;
  std::uint64_t seed = 1;
  int hole_track_checks = 0, hole_track_wrong = 0;
  int careless_track_checks = 0, careless_track_wrong = 0;
  double hole_track_worst_m = 0.0, careless_track_worst_m = 0.0;

  RenderOptions options() {
    RenderOptions o;
    o.supersample = 2;
    o.noise_std = 2.0;
    o.seed = seed++;
    return o;
  }

  void checkTrack(const TargetTracker& t, int* checks, int* wrong, double* worst) const {
    const TargetEstimate hole = t.hole(t_ns);
    if (hole.status != TargetStatus::kTracking) return;
    const double err = (hole.T_W.translation() - scene.T_W_H().translation()).norm();
    ++*checks;
    *worst = std::max(*worst, err);
    if (err > kFalseHoleM) ++*wrong;
  }

  /// The arm configuration holding the tool tip at T_W_E with the base at `yaw`, from q's branch.
  VectorN hold(const VectorN& q, double yaw, const Eigen::Isometry3d& T_W_E) {
    IkOptions ik;
    ik.locked[0] = true;
    VectorN q_init = q;
    q_init[0] = yaw;
    const IkResult r = solveFramePoseIk(model, data, model.ee_frame, T_W_E, q_init, ik);
    EXPECT_EQ(r.status, IkStatus::kConverged) << "yaw " << yaw;
    return r.q;
  }

  /// One camera frame at q: render, detect, estimate, track. Returns the hole detection and the
  /// render (for the truth). `box_from_tracker`: without a box pose of its own, predict the box
  /// from the tracker's estimate (what a mission does for cam1, which sees few whole tags).
  HoleDetection frame(int index, const VectorN& q, bool box_from_tracker, RenderResult* image,
                      BoxPose* box_out) {
    const CameraModel& cam = index == 0 ? cam0 : cam1;
    t_ns += kFramePeriodNs;
    for (const std::int64_t dt : {-20'000'000LL, 0LL, 20'000'000LL}) {
      tracker.addJointState(t_ns + dt, q);
      careless_tracker.addJointState(t_ns + dt, q);
    }
    const Eigen::Isometry3d T_W_C = cameraPoseInWorld(model, data, q, cam);
    *image = renderer.render(cam, T_W_C, q, options());
    const GrayImageView view{image->gray.data(), image->width, image->height, image->width};
    const BoxPose own_box = estimateBoxPose(cam, scene, detector.detect(view));
    BoxPose box = own_box;
    if (!box.ok() && box_from_tracker) {
      const TargetEstimate b = tracker.box(t_ns);
      if (b.status == TargetStatus::kTracking) {
        const auto quads = box.detected_quads;
        box = BoxPose{};
        box.status = BoxPoseStatus::kOk;
        box.T_C_O = T_W_C.inverse() * b.T_W;
        box.covariance.bottomRightCorner<3, 3>() =
            T_W_C.linear().transpose() * b.position_covariance * T_W_C.linear();
        box.covariance.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * 1e-8;
        box.detected_quads = quads;
      }
    }
    const Eigen::Vector3d up_C = T_W_C.linear().transpose() * Eigen::Vector3d::UnitZ();
    CameraFrame f;
    f.camera_index = index;
    f.exposure_ns = t_ns;
    f.box = own_box;  // the tracker's own prediction is no measurement of the box
    f.hole = detectHole(cam, scene, view, &box, &up_C);
    tracker.addFrame(f);
    checkTrack(tracker, &hole_track_checks, &hole_track_wrong, &hole_track_worst_m);

    CameraFrame careless = f;
    HoleDetectorOptions permissive;
    permissive.min_range_m = 0.0;
    permissive.max_range_m = 1e3;
    careless.hole = detectHole(cam, scene, view, nullptr, nullptr, permissive);
    if (careless.hole.found) {
      const double err = (careless.hole.center_C - image->T_C_H.translation()).norm();
      ++careless_found;
      if (err > kFalseHoleM) ++careless_false;
      if (err > kNotTheHoleM) ++careless_not_the_hole;
    }
    BoxPose without = box;
    without.status = BoxPoseStatus::kNoTags;
    const HoleDetection checked = detectHole(cam, scene, view, &without, &up_C);
    if (checked.found) {
      ++checked_found;
      if ((checked.center_C - image->T_C_H.translation()).norm() > kNotTheHoleM)
        ++checked_not_the_hole;
    }
    careless_tracker.addFrame(careless);
    checkTrack(careless_tracker, &careless_track_checks, &careless_track_wrong,
               &careless_track_worst_m);
    *box_out = box;
    return f.hole;
  }
};

VectorN startQ() {
  VectorN q;
  q << 0, 0, -16.2, 0, 68.3, 0, 84.5, 0;
  return q * M_PI / 180.0;
}

TEST(NoFalseHoles, RenderedSweepsWithTheHoleHiddenAndVisible) {
  Pipeline p;
  VectorN q = startQ();
  forwardKinematics(p.model, p.data, q);
  const Eigen::Isometry3d T_W_E = framePose(p.model, p.data, p.model.ee_frame);
  const Eigen::Vector3d hole_W = p.scene.T_W_H().translation();

  // cam0: base yaw 0..120 deg, tool held. cam1 rides along (the tool is held, so it sees the same
  // view: once with its own box pose, once with the tracker's).
  Counts cam0, cam1_own, cam1_tracked;
  for (int yaw_deg = 0; yaw_deg <= 120; yaw_deg += 5) {
    q = p.hold(q, yaw_deg * M_PI / 180.0, T_W_E);
    RenderResult image;
    BoxPose box;
    const HoleDetection hole = p.frame(0, q, false, &image, &box);
    const double vis = visibleFraction(p.cam0, p.scene, image);
    const double err = (hole.center_C - image.T_C_H.translation()).norm();
    cam0.add(classify(vis), hole, box.ok(), err);
    std::printf("[cam0 yaw %3d] visible %3.0f%%: box %s, hole %s (%s) %s%s\n", yaw_deg, 100 * vis,
                toString(box.status), toString(hole.status), toString(hole.method),
                hole.found ? (std::to_string(1e3 * err).substr(0, 5) + " mm").c_str() : "",
                hole.reason.c_str());
    EXPECT_FALSE(hole.found && err > kFalseHoleM) << "cam0 yaw " << yaw_deg;
  }

  // cam1: at base yaw 0 the tool moves so that the peg's tip crosses the line of sight from cam1
  // to the hole (s = 1: the tip is on it), cam0 keeps tracking the box.
  q = p.hold(startQ(), 0.0, T_W_E);
  const Eigen::Vector3d c1 = cameraPoseInWorld(p.model, p.data, q, p.cam1).translation();
  const Eigen::Vector3d tip = T_W_E.translation();
  const double top_z = hole_W.z();
  const Eigen::Vector3d hit = c1 + (top_z - c1.z()) / (tip.z() - c1.z()) * (tip - c1);
  Eigen::Vector3d shift = hole_W - hit;
  shift.z() = 0.0;
  for (int k = 0; k <= 10; ++k) {
    const double s = 0.12 * k;
    Eigen::Isometry3d target = T_W_E;
    target.translation() += s * shift;
    q = p.hold(q, 0.0, target);
    RenderResult image;
    BoxPose box;
    p.frame(0, q, false, &image, &box);  // cam0 keeps the box tracked
    for (const bool from_tracker : {false, true}) {
      const HoleDetection hole = p.frame(1, q, from_tracker, &image, &box);
      const double vis = visibleFraction(p.cam1, p.scene, image);
      const double err = (hole.center_C - image.T_C_H.translation()).norm();
      (from_tracker ? cam1_tracked : cam1_own).add(classify(vis), hole, box.ok(), err);
      std::printf("[cam1 s %.2f %s] visible %3.0f%%: box %s, hole %s (%s) %s%s\n", s,
                  from_tracker ? "tracker box" : "own box    ", 100 * vis, toString(box.status),
                  toString(hole.status), toString(hole.method),
                  hole.found ? (std::to_string(1e3 * err).substr(0, 5) + " mm ").c_str() : "",
                  hole.reason.c_str());
      EXPECT_FALSE(hole.found && err > kFalseHoleM) << "cam1 s " << s;
    }
  }
  cam0.print("cam0 yaw sweep");
  cam1_own.print("cam1 peg sweep, own box pose");
  cam1_tracked.print("cam1 peg sweep, tracker's box");
  const TargetEstimate hole_track = p.tracker.hole(p.t_ns);
  std::printf(
      "[no false holes] tracker: hole tracked in %d frames, worst %.2f mm, %d beyond 10 mm; "
      "%d measurements rejected as inconsistent with the box\n",
      p.hole_track_checks, 1e3 * p.hole_track_worst_m, p.hole_track_wrong,
      hole_track.rejected_inconsistent);

  for (const Counts* c : {&cam0, &cam1_own, &cam1_tracked}) {
    EXPECT_EQ(c->false_holes, 0);
    EXPECT_EQ(c->hidden_found, 0);
    // Every hidden mouth with a box pose is reported occluded, not merely not found.
    EXPECT_EQ(c->hidden_occluded, c->hidden_with_box);
  }
  // Both sweeps see the mouth hidden and wholly visible.
  EXPECT_GE(cam0.hidden, 5);
  EXPECT_GE(cam0.visible, 5);
  EXPECT_GE(cam1_own.hidden, 2);
  EXPECT_GE(cam1_own.visible, 3);
  EXPECT_GE(cam0.visibleRate(), 0.9);
  EXPECT_GE(cam1_own.visibleRate(), 0.9);
  EXPECT_GE(cam1_tracked.visibleRate(), 0.9);
  EXPECT_EQ(p.hole_track_wrong, 0);
  EXPECT_GT(p.hole_track_checks, 0);
  // The careless caller's false holes all come while the box is tracked: all rejected.
  const TargetEstimate careless_track = p.careless_tracker.hole(p.t_ns);
  std::printf(
      "[no false holes] careless caller: %d direct holes, %d false; its tracker rejected %d as "
      "inconsistent with the box, hole tracked in %d frames, "
      "worst %.2f mm, %d beyond 10 mm\n",
      p.careless_found, p.careless_false, careless_track.rejected_inconsistent,
      p.careless_track_checks, 1e3 * p.careless_track_worst_m, p.careless_track_wrong);
  std::printf(
      "[no false holes] direct search as if without a box pose: careless %d found, %d not the "
      "hole (> 100 mm off); with the plausibility checks %d found, %d not the hole\n",
      p.careless_found, p.careless_not_the_hole, p.checked_found, p.checked_not_the_hole);
  EXPECT_GT(p.careless_not_the_hole, 0);  // the hazard is real on these sweeps
  EXPECT_EQ(p.checked_not_the_hole, 0);
  EXPECT_GT(p.careless_false, 0);
  EXPECT_GE(careless_track.rejected_inconsistent, p.careless_false);
  EXPECT_EQ(p.careless_track_wrong, 0);
}

}  // namespace
}  // namespace samfov
