#include "samfov/perception/box_pose.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "samfov/perception/radtan_distortion.hpp"
#include "samfov/perception/tag_pose.hpp"

namespace samfov {
namespace {

struct Correspondence {
  int tag_id;
  Eigen::Vector3d p_O;
  Eigen::Vector2d uv;
};

/// Distorted reprojection residual of one box point; pose = [angle-axis (3), translation (3)].
struct ReprojectionResidual {
  ReprojectionResidual(const CameraModel& cam, const Eigen::Vector3d& p_O,
                       const Eigen::Vector2d& uv)
      : cam_(cam), p_O_(p_O), uv_(uv) {}

  template <typename T>
  bool operator()(const T* const pose, T* residual) const {
    const T point[3] = {T(p_O_.x()), T(p_O_.y()), T(p_O_.z())};
    T p_C[3];
    ceres::AngleAxisRotatePoint(pose, point, p_C);
    p_C[0] += pose[3];
    p_C[1] += pose[4];
    p_C[2] += pose[5];
    if (p_C[2] < T(1e-6)) return false;
    const T x = p_C[0] / p_C[2], y = p_C[1] / p_C[2];
    T xd, yd;
    distortRadtan(cam_.distortion.data(), x, y, &xd, &yd);
    residual[0] = T(cam_.fx) * xd + T(cam_.cx) - T(uv_.x());
    residual[1] = T(cam_.fy) * yd + T(cam_.cy) - T(uv_.y());
    return true;
  }

  const CameraModel& cam_;
  Eigen::Vector3d p_O_;
  Eigen::Vector2d uv_;
};

double rmsOf(const CameraModel& cam, const std::vector<Correspondence>& points,
             const Eigen::Isometry3d& T_C_O) {
  if (points.empty()) return std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (const auto& c : points) {
    Eigen::Vector2d uv;
    if (!project(cam, T_C_O * c.p_O, &uv)) return std::numeric_limits<double>::infinity();
    sum += (uv - c.uv).squaredNorm();
  }
  return std::sqrt(sum / points.size());
}

double tagRms(const CameraModel& cam, const std::vector<Correspondence>& points, int tag_id,
              const Eigen::Isometry3d& T_C_O) {
  double sum = 0.0;
  int n = 0;
  for (const auto& c : points) {
    if (c.tag_id != tag_id) continue;
    Eigen::Vector2d uv;
    if (!project(cam, T_C_O * c.p_O, &uv)) return std::numeric_limits<double>::infinity();
    sum += (uv - c.uv).squaredNorm();
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

/// Ceres refinement; returns the refined pose and fills the covariance when asked.
Eigen::Isometry3d refine(const CameraModel& cam, const std::vector<Correspondence>& points,
                         const Eigen::Isometry3d& T_init, const BoxPoseOptions& options,
                         Eigen::Matrix<double, 6, 6>* covariance) {
  double pose[6];
  const Eigen::AngleAxisd aa(T_init.linear());
  const Eigen::Vector3d rvec = aa.angle() * aa.axis();
  for (int i = 0; i < 3; ++i) {
    pose[i] = rvec[i];
    pose[3 + i] = T_init.translation()[i];
  }
  ceres::Problem problem;
  for (const auto& c : points) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ReprojectionResidual, 2, 6>(
                                 new ReprojectionResidual(cam, c.p_O, c.uv)),
                             new ceres::HuberLoss(options.huber_px), pose);
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-12;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.logging_type = ceres::SILENT;
  solver_options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d r(pose[0], pose[1], pose[2]);
  if (r.norm() > 1e-15) T.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose[3], pose[4], pose[5]);
  if (!T.matrix().allFinite()) return T_init;

  if (covariance != nullptr && points.size() >= 4) {
    ceres::Covariance::Options cov_options;
    cov_options.algorithm_type = ceres::DENSE_SVD;
    cov_options.null_space_rank = -1;
    ceres::Covariance cov(cov_options);
    std::vector<std::pair<const double*, const double*>> blocks{{pose, pose}};
    if (cov.Compute(blocks, &problem)) {
      double c[36];
      cov.GetCovarianceBlock(pose, pose, c);
      Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> C(c);
      // Residual variance per coordinate (unit-weight variance).
      const double dof = std::max(1.0, 2.0 * points.size() - 6.0);
      const double rms = rmsOf(cam, points, T);
      const double sigma2 = rms * rms * 2.0 * points.size() / dof;
      // Angle-axis perturbations are close to rotation perturbations in C for the reported
      // accuracy; translation block as is.
      *covariance = C * sigma2;
    }
  }
  return T;
}

}  // namespace

const char* toString(BoxPoseStatus status) {
  switch (status) {
    case BoxPoseStatus::kOk:
      return "ok";
    case BoxPoseStatus::kNoTags:
      return "no_tags";
    case BoxPoseStatus::kInconsistent:
      return "inconsistent";
  }
  return "unknown";
}

std::vector<int> tagsExpectedInView(const CameraModel& cam, const Scene& scene,
                                    const Eigen::Isometry3d& T_C_O) {
  std::vector<int> ids;
  for (const TagMarker& tag : scene.tags) {
    const Eigen::Isometry3d T_C_tag = T_C_O * tag.T_O_tag;
    // Visible face: the tag's z points into the tag, away from a camera that sees its face, so
    // z . (tag position in C) > 0.
    if (T_C_tag.linear().col(2).dot(T_C_tag.translation()) <= 0.0) continue;
    bool inside = true;
    for (const auto& p_O : tagCornersInBox(tag)) {
      Eigen::Vector2d uv;
      if (!project(cam, T_C_O * p_O, &uv) || uv.x() < 0 || uv.y() < 0 || uv.x() > cam.width - 1 ||
          uv.y() > cam.height - 1) {
        inside = false;
        break;
      }
    }
    if (inside) ids.push_back(tag.id);
  }
  return ids;
}

BoxPose estimateBoxPose(const CameraModel& cam, const Scene& scene,
                        const std::vector<TagDetection>& detections,
                        const BoxPoseOptions& options) {
  BoxPose out;
  out.detected_quads.reserve(detections.size());
  for (const TagDetection& d : detections) out.detected_quads.push_back(d.corners);
  std::vector<Correspondence> points;
  std::vector<const TagDetection*> scene_detections;
  for (const TagDetection& d : detections) {
    const TagMarker* tag = scene.findTag(d.id);
    if (tag == nullptr) continue;
    // A duplicate id (two detections of one scene tag) cannot both be right: keep the first.
    if (std::find(out.used_tags.begin(), out.used_tags.end(), d.id) != out.used_tags.end())
      continue;
    const auto corners_O = tagCornersInBox(*tag);
    for (int k = 0; k < 4; ++k) points.push_back({d.id, corners_O[k], d.corners[k]});
    out.used_tags.push_back(d.id);
    scene_detections.push_back(&d);
  }
  if (points.empty()) {
    out.status = BoxPoseStatus::kNoTags;
    return out;
  }
  // Initial guess: each tag's IPPE solutions carried to O; the one that best explains all corners.
  Eigen::Isometry3d best_T = Eigen::Isometry3d::Identity();
  double best_rms = std::numeric_limits<double>::infinity();
  for (const TagDetection* d : scene_detections) {
    const TagMarker* tag = scene.findTag(d->id);
    const TagPose pose = estimateTagPoseIppe(cam, d->corners, tag->size_m);
    if (!pose.valid) continue;
    const Eigen::Isometry3d T_C_O = pose.T_C_tag * tag->T_O_tag.inverse();
    const double rms = rmsOf(cam, points, T_C_O);
    if (rms < best_rms) {
      best_rms = rms;
      best_T = T_C_O;
    }
  }
  if (!std::isfinite(best_rms)) {
    out.status = BoxPoseStatus::kInconsistent;
    return out;
  }
  Eigen::Isometry3d T = refine(cam, points, best_T, options, nullptr);
  // Drop tags that disagree with the consensus (misdetections, wrong ids), then re-solve.
  for (int round = 0; round < 3 && out.used_tags.size() > 1; ++round) {
    int worst_id = -1;
    double worst = options.outlier_tag_px;
    for (int id : out.used_tags) {
      const double r = tagRms(cam, points, id, T);
      if (r > worst) {
        worst = r;
        worst_id = id;
      }
    }
    if (worst_id < 0) break;
    out.rejected_tags.push_back(worst_id);
    out.used_tags.erase(std::find(out.used_tags.begin(), out.used_tags.end(), worst_id));
    points.erase(std::remove_if(points.begin(), points.end(),
                                [&](const Correspondence& c) { return c.tag_id == worst_id; }),
                 points.end());
    T = refine(cam, points, T, options, nullptr);
  }
  T = refine(cam, points, T, options, options.compute_covariance ? &out.covariance : nullptr);
  out.T_C_O = T;
  out.num_points = static_cast<int>(points.size());
  out.rms_px = rmsOf(cam, points, T);
  out.status = out.rms_px <= options.max_rms_px ? BoxPoseStatus::kOk : BoxPoseStatus::kInconsistent;
  for (int id : tagsExpectedInView(cam, scene, T)) {
    const bool seen = std::any_of(detections.begin(), detections.end(),
                                  [&](const TagDetection& d) { return d.id == id; });
    if (!seen) out.occluded_tags.push_back(id);
  }
  return out;
}

}  // namespace samfov
