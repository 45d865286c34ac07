#include "samfov/fov/view_objective.hpp"

#include <algorithm>
#include <cmath>

#include "samfov/model/kinematics.hpp"
#include "samfov/perception/camera_mount.hpp"

namespace samfov::fov {
namespace {

constexpr double kMinDepth = 0.01;  // m: closer than this to the camera plane is "behind"
constexpr int kJoystickResiduals = 6;

double marginToBorder(const CameraModel& cam, const Eigen::Vector2d& uv) {
  return std::min(std::min(uv.x() + 0.5, cam.width - 0.5 - uv.x()),
                  std::min(uv.y() + 0.5, cam.height - 0.5 - uv.y()));
}

}  // namespace

double ViewTerms::total() const {
  return hidden + clearance + in_frame + viewing_angle + image_size + joystick_orthogonal +
         joystick_aligned + joystick_handedness + joint_limits + yaw_change;
}

ViewObjective::ViewObjective(const RobotModel& model, const CameraModel& camera,
                             const FovConfig& config)
    : model_(model), camera_(camera), config_(config), oracle_(model) {
  mount_frame_ = cameraMountFrame(model, camera);
  // The normalised radius of the image corners, and where r (1 + k1 r^2 + k2 r^4 + k3 r^6)
  // stops increasing: the distortion is trusted up to the smaller of 1.5x the first and the
  // second (beyond it the polynomial folds back and would pull far points into the image).
  double corner_radius = 0.0;
  for (const Eigen::Vector2d& uv :
       {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(camera.width - 0.5, -0.5),
        Eigen::Vector2d(-0.5, camera.height - 0.5),
        Eigen::Vector2d(camera.width - 0.5, camera.height - 0.5)}) {
    corner_radius = std::max(corner_radius, unproject(camera, uv).head<2>().norm());
  }
  valid_radius_ = 1.5 * corner_radius;
  const auto& k = camera.distortion;
  for (double r = 0.0; r < valid_radius_; r += 1e-3) {
    const double r2 = r * r;
    const double slope = 1.0 + 3.0 * k[0] * r2 + 5.0 * k[1] * r2 * r2 + 7.0 * k[4] * r2 * r2 * r2;
    if (slope < 0.2) {
      valid_radius_ = r;
      break;
    }
  }
}

void ViewObjective::setTargets(const ViewTargets& targets) {
  targets_ = targets;
  features_ = makeFeatures(targets, config_.hole_rim_points);
  tag_count_ = targets.T_W_O ? static_cast<int>(targets.tags.size()) : 0;
  oracle_.setTargetBox(targets.T_W_O, targets.box_size_m);
}

int ViewObjective::residualCount() const {
  // clearance + in_frame per feature, viewing angle per tag, 2 sizes, 6 joystick, joints, yaw.
  return 2 * static_cast<int>(features_.size()) + tag_count_ + 2 + kJoystickResiduals + kDof + 1;
}

double ViewObjective::hinge(double x) const {
  const double d = config_.hinge_smoothing;
  if (x <= 0.0) return 0.0;
  if (x < d) return 0.5 * x * x / d;
  return x - 0.5 * d;
}

bool ViewObjective::projectGuarded(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
                                   double* margin_px) const {
  if (!(p_C.z() > kMinDepth)) {
    *margin_px = -10.0 * config_.in_frame_margin_px;
    return false;
  }
  Eigen::Vector2d xy = p_C.head<2>() / p_C.z();
  const double r = xy.norm();
  double excess_px = 0.0;
  if (r > valid_radius_) {
    excess_px = camera_.fx * (r - valid_radius_);
    xy *= valid_radius_ / r;
  }
  const Eigen::Vector2d xd = distortNormalized(camera_, xy);
  *uv = Eigen::Vector2d(camera_.fx * xd.x() + camera_.cx, camera_.fy * xd.y() + camera_.cy);
  *margin_px = marginToBorder(camera_, *uv) - excess_px;
  return true;
}

void ViewObjective::evaluate(const VectorN& q, double psi_reference, ViewEvaluation* out,
                             bool exact, bool robust) {
  compute(q, psi_reference, out, nullptr, exact, robust);
}

void ViewObjective::residuals(const VectorN& q, double psi_reference, double* r) {
  compute(q, psi_reference, nullptr, r, false);
}

void ViewObjective::compute(const VectorN& q, double psi_reference, ViewEvaluation* out, double* r,
                            bool exact, bool robust_scoring) {
  ++evaluations_;
  const FovWeights& w = config_.weights;
  const bool full = out != nullptr;
  forwardKinematics(model_, data_, q);
  const Eigen::Isometry3d T_W_C = framePose(model_, data_, mount_frame_) * camera_.T_mount_C;
  const Eigen::Isometry3d T_C_W = T_W_C.inverse();
  const Eigen::Vector3d p_W_C = T_W_C.translation();
  const Eigen::Isometry3d T_W_E = framePose(model_, data_, model_.ee_frame);
  oracle_.setConfiguration(q);  // capsule end points (clearance) and Bullet poses (ray tests)

  const int n = static_cast<int>(features_.size());
  ViewTerms terms;
  double* res = r;
  if (!res) {
    scratch_.resize(residualCount());
    res = scratch_.data();
  }
  int k = 0;
  if (full) {
    out->features.assign(n, FeatureView{});
    out->visible_count = out->hidden_count = 0;
  }
  const double sqrt_feature = n > 0 ? 1.0 / std::sqrt(static_cast<double>(n)) : 0.0;
  for (int i = 0; i < n; ++i) {
    const ViewFeature& f = features_[i];
    int nearest = -1;
    const double clearance = oracle_.clearance(p_W_C, f.p_W, &nearest);
    res[k++] = std::sqrt(w.clearance) * sqrt_feature *
               (std::isfinite(clearance) ? hinge(1.0 - clearance / config_.clearance_safe_m) : 0.0);
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();
    double margin = 0.0;
    const bool in_front = projectGuarded(T_C_W * f.p_W, &uv, &margin);
    res[k++] =
        std::sqrt(w.in_frame) * sqrt_feature * hinge(1.0 - margin / config_.in_frame_margin_px);
    if (full) {
      FeatureView& v = out->features[i];
      v.in_front = in_front;
      v.pixel = uv;
      v.margin_px = margin;
      v.in_frame = in_front && margin > 0.0;
      v.front_facing = f.n_W.dot(p_W_C - f.p_W) > 0.0;
      v.clearance_m = std::isfinite(clearance) ? clearance : 1e9;
      if (v.in_frame) {
        const RayHit hit =
            exact ? oracle_.firstHit(p_W_C, f.p_W)
                  : oracle_.firstHitCulled(p_W_C, f.p_W, v.front_facing, clearance, nearest);
        v.occluder = hit.shape;
        v.occluded = hit.shape >= 0;
        if (v.occluded) v.occluded_by = oracle_.shapeName(hit.shape);
      }
      v.visible = v.in_frame && !v.occluded;
      (v.visible ? out->visible_count : out->hidden_count)++;
    }
  }
  if (full && n > 0) {
    // A tag with one feature hidden is not detected: the tags count whole, each 1/T of the
    // tag group; the hole (an ellipse fit survives a partly hidden rim) counts by features.
    // With both targets known, each group weighs half.
    // Scored as seen only with a margin: at the edge of a visibility plateau (where the
    // yaw-change cost would otherwise park the optimum) any motion would lose the feature.
    auto robust = [this, robust_scoring](const FeatureView& v) {
      return v.visible && (!robust_scoring || (v.clearance_m >= config_.visible_clearance_m &&
                                               v.margin_px >= config_.visible_margin_px));
    };
    int tags_lost = 0, hole_hidden = 0, hole_features = 0;
    int last_tag = -1;
    bool tag_lost = false;
    for (int i = 0; i <= n; ++i) {
      const bool tag_feature = i < n && features_[i].tag_id >= 0;
      if (i == n || !tag_feature || features_[i].tag_id != last_tag) {
        if (last_tag >= 0 && tag_lost) ++tags_lost;
        last_tag = tag_feature ? features_[i].tag_id : -1;
        tag_lost = false;
      }
      if (i == n) break;
      if (tag_feature) {
        tag_lost = tag_lost || !robust(out->features[i]);
      } else {
        ++hole_features;
        hole_hidden += !robust(out->features[i]);
      }
    }
    double lost = 0.0;
    int groups = 0;
    if (tag_count_ > 0) {
      lost += static_cast<double>(tags_lost) / tag_count_;
      ++groups;
    }
    if (hole_features > 0) {
      lost += static_cast<double>(hole_hidden) / hole_features;
      ++groups;
    }
    terms.hidden = groups > 0 ? w.hidden * lost / groups : 0.0;
  }

  // Viewing angle of every tag (its centre feature carries the normal).
  const double sqrt_tag = tag_count_ > 0 ? 1.0 / std::sqrt(static_cast<double>(tag_count_)) : 0.0;
  for (const ViewFeature& f : features_) {
    if (f.kind != FeatureKind::kTagCentre) continue;
    const double cosine = std::clamp(f.n_W.dot((p_W_C - f.p_W).normalized()), -1.0, 1.0);
    res[k++] = std::sqrt(w.viewing_angle) * sqrt_tag * (1.0 - cosine);
  }

  // Image sizes: the box top face's longer image diagonal, the hole's image diameter.
  auto pixelOf = [&](const Eigen::Vector3d& p_W, Eigen::Vector2d* uv) {
    const Eigen::Vector3d p_C = T_C_W * p_W;
    if (!(p_C.z() > kMinDepth)) return false;
    *uv = projectUndistorted(camera_, p_C);
    return true;
  };
  double box_px = 0.0, hole_px = 0.0;
  if (targets_.T_W_O) {
    const Eigen::Vector3d& s = targets_.box_size_m;
    Eigen::Vector2d a, b, c, d;
    const Eigen::Isometry3d& T = *targets_.T_W_O;
    if (pixelOf(T * Eigen::Vector3d(-s.x() / 2, -s.y() / 2, 0), &a) &&
        pixelOf(T * Eigen::Vector3d(s.x() / 2, s.y() / 2, 0), &b) &&
        pixelOf(T * Eigen::Vector3d(s.x() / 2, -s.y() / 2, 0), &c) &&
        pixelOf(T * Eigen::Vector3d(-s.x() / 2, s.y() / 2, 0), &d)) {
      box_px = std::max((a - b).norm(), (c - d).norm());
    }
    res[k++] = std::sqrt(0.5 * w.image_size) * hinge(1.0 - box_px / config_.box_size_ref_px);
  } else {
    res[k++] = 0.0;
  }
  if (targets_.T_W_H) {
    const double rad = 0.5 * targets_.hole_diameter_m;
    const Eigen::Isometry3d& T = *targets_.T_W_H;
    for (int i = 0; i < 4; ++i) {  // 4 diameters, 45 deg apart
      const double a = M_PI * i / 4.0;
      Eigen::Vector2d u0, u1;
      const Eigen::Vector3d e(rad * std::cos(a), rad * std::sin(a), 0.0);
      if (pixelOf(T * e, &u0) && pixelOf(T * (-e), &u1))
        hole_px = std::max(hole_px, (u0 - u1).norm());
    }
    res[k++] = std::sqrt(0.5 * w.image_size) * hinge(1.0 - hole_px / config_.hole_size_ref_px);
  } else {
    res[k++] = 0.0;
  }

  // Joystick axes through the image Jacobian of the tool tip.
  JoystickView joy;
  {
    Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY();
    if (config_.joystick_frame == JoystickFrame::kBase) {
      const Eigen::Matrix3d R_W_B = framePose(model_, data_, model_.platform_frame).linear();
      ex = R_W_B.col(0);
      ey = R_W_B.col(1);
    } else if (config_.joystick_frame == JoystickFrame::kCamera) {
      ex = T_C_W.linear().row(0).transpose();   // x_C in W
      ey = -T_C_W.linear().row(1).transpose();  // -y_C: image up
    }
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> J_uv_p;
    const Eigen::Vector3d p_C = T_C_W * T_W_E.translation();
    if (p_C.z() > kMinDepth && project(camera_, p_C, &uv, &J_uv_p)) {
      const Eigen::Matrix<double, 2, 3> J_uv_W = J_uv_p * T_C_W.linear();
      joy.x_px_per_m = J_uv_W * ex;
      joy.y_px_per_m = J_uv_W * ey;
      const double na = joy.x_px_per_m.norm(), nb = joy.y_px_per_m.norm();
      joy.valid = na > 1e-9 && nb > 1e-9;
      if (joy.valid) {
        const Eigen::Vector2d a = joy.x_px_per_m / na, b = joy.y_px_per_m / nb;
        const double cross = a.x() * b.y() - a.y() * b.x();
        joy.angle_deg = std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / M_PI;
        joy.mirrored = cross > 0.0;
        // |a - right|^2 + |b - up|^2 = 2 (1 - cos) per axis: 0 aligned, 4 per axis reversed.
        const double s_align = std::sqrt(0.5 * w.joystick_aligned);
        res[k++] = std::sqrt(w.joystick_orthogonal) * a.dot(b);
        res[k++] = s_align * (a.x() - 1.0);  // x -> right (+u)
        res[k++] = s_align * a.y();
        res[k++] = s_align * b.x();  // y -> up (-v)
        res[k++] = s_align * (b.y() + 1.0);
        res[k++] = std::sqrt(w.joystick_handedness) * hinge(cross);
      }
    }
    if (!joy.valid) {
      // No mapping at all: as bad as reversed axes.
      res[k++] = std::sqrt(w.joystick_orthogonal);
      res[k++] = std::sqrt(0.5 * w.joystick_aligned) * 2.0;
      res[k++] = 0.0;
      res[k++] = 0.0;
      res[k++] = std::sqrt(0.5 * w.joystick_aligned) * 2.0;
      res[k++] = std::sqrt(w.joystick_handedness) * hinge(1.0);
    }
  }

  // Joint-limit margins of the predicted configuration.
  const double sqrt_joint = 1.0 / std::sqrt(static_cast<double>(kDof));
  for (int i = 0; i < kDof; ++i) {
    const JointLimits& lim = model_.bodies[i].limits;
    const double margin = std::min(q[i] - lim.lower, lim.upper - q[i]);
    res[k++] = std::sqrt(w.joint_limits) * sqrt_joint *
               hinge(1.0 - margin / config_.joint_margin_safe_rad);
  }
  res[k++] = std::sqrt(w.yaw_change) * (q[0] - psi_reference);

  if (full) {
    // Sum the residual blocks into their terms (same layout as above).
    int j = 0;
    for (int i = 0; i < n; ++i) {
      terms.clearance += res[j] * res[j];
      terms.in_frame += res[j + 1] * res[j + 1];
      j += 2;
    }
    for (int i = 0; i < tag_count_; ++i, ++j) terms.viewing_angle += res[j] * res[j];
    for (int i = 0; i < 2; ++i, ++j) terms.image_size += res[j] * res[j];
    terms.joystick_orthogonal = res[j] * res[j];
    for (int i = 1; i <= 4; ++i) terms.joystick_aligned += res[j + i] * res[j + i];
    terms.joystick_handedness = res[j + 5] * res[j + 5];
    j += kJoystickResiduals;
    for (int i = 0; i < kDof; ++i, ++j) terms.joint_limits += res[j] * res[j];
    terms.yaw_change = res[j] * res[j];
    out->psi = q[0];
    out->terms = terms;
    out->score = -terms.total();
    out->joystick = joy;
  }
}

}  // namespace samfov::fov
