#include "samfov/calibration/intrinsic_calibration.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "samfov/calibration/reprojection.hpp"
#include "samfov/core/error.hpp"

namespace samfov {
namespace {

using calib_detail::kIntrinsicsSize;
using calib_detail::kPoseSize;

/// Reprojection residual of one target point; with fix_aspect, fx = aspect * fy and k[0] is
/// held constant (unused).
struct IntrinsicReprojection {
  IntrinsicReprojection(const Eigen::Vector3d& p_T, const Eigen::Vector2d& uv, double aspect)
      : p_T(p_T), uv(uv), aspect(aspect) {}
  template <typename T>
  bool operator()(const T* k, const T* pose, T* residual) const {
    T kk[kIntrinsicsSize];
    for (int i = 0; i < kIntrinsicsSize; ++i) kk[i] = k[i];
    if (aspect > 0.0) kk[0] = T(aspect) * k[1];
    const T p[3] = {T(p_T.x()), T(p_T.y()), T(p_T.z())};
    T p_C[3];
    calib_detail::transformPoint(pose, p, p_C);
    T proj[2];
    calib_detail::projectRadtan(kk, p_C, proj);
    residual[0] = proj[0] - T(uv.x());
    residual[1] = proj[1] - T(uv.y());
    return true;
  }
  Eigen::Vector3d p_T;
  Eigen::Vector2d uv;
  double aspect;  // <= 0: fx free
};

struct UsableView {
  std::size_t index;  // into views
  std::vector<Eigen::Vector3d> p_T;
  std::vector<Eigen::Vector2d> uv;
};

struct Solution {
  std::array<double, kIntrinsicsSize> k{};
  std::vector<std::array<double, kPoseSize>> poses;
  double opencv_rms = 0.0;
  std::array<double, 9> opencv_std{};
};

Solution solveOpenCv(const std::vector<UsableView>& usable, int width, int height,
                     const IntrinsicOptions& options) {
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const UsableView& v : usable) {
    std::vector<cv::Point3f> obj;
    std::vector<cv::Point2f> img;
    for (std::size_t i = 0; i < v.p_T.size(); ++i) {
      obj.emplace_back(static_cast<float>(v.p_T[i].x()), static_cast<float>(v.p_T[i].y()),
                       static_cast<float>(v.p_T[i].z()));
      img.emplace_back(static_cast<float>(v.uv[i].x()), static_cast<float>(v.uv[i].y()));
    }
    object_points.push_back(obj);
    image_points.push_back(img);
  }
  int flags = 0;
  if (options.fix_aspect) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (options.fix_k3) flags |= cv::CALIB_FIX_K3;
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F);  // fx/fy = 1 for CALIB_FIX_ASPECT_RATIO
  cv::Mat dist = cv::Mat::zeros(1, 5, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat std_intrinsics, std_extrinsics, per_view;
  Solution s;
  try {
    s.opencv_rms = cv::calibrateCamera(
        object_points, image_points, cv::Size(width, height), K, dist, rvecs, tvecs, std_intrinsics,
        std_extrinsics, per_view, flags,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, DBL_EPSILON));
  } catch (const cv::Exception& e) {
    throw Error("calibrateIntrinsics", std::string("cv::calibrateCamera failed: ") + e.what());
  }
  s.k = {K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2),
         K.at<double>(1, 2), dist.at<double>(0), dist.at<double>(1),
         dist.at<double>(2), dist.at<double>(3), dist.at<double>(4)};
  for (int i = 0; i < 9 && i < std_intrinsics.rows; ++i)
    s.opencv_std[i] = std_intrinsics.at<double>(i);
  if (options.fix_aspect) s.opencv_std[0] = s.opencv_std[1] * s.k[0] / s.k[1];  // fx = a fy
  for (std::size_t v = 0; v < usable.size(); ++v) {
    std::array<double, kPoseSize> pose{};
    for (int i = 0; i < 3; ++i) {
      pose[i] = rvecs[v].at<double>(i);
      pose[3 + i] = tvecs[v].at<double>(i);
    }
    s.poses.push_back(pose);
  }
  return s;
}

/// Ceres refinement in place; returns the 1-sigma standard deviations of the intrinsics.
std::array<double, 9> refineCeres(const std::vector<UsableView>& usable,
                                  const IntrinsicOptions& options, Solution& s,
                                  std::vector<std::string>& warnings) {
  ceres::Problem problem;
  const double aspect = options.fix_aspect ? s.k[0] / s.k[1] : 0.0;
  int residual_count = 0;
  for (std::size_t v = 0; v < usable.size(); ++v) {
    for (std::size_t i = 0; i < usable[v].p_T.size(); ++i) {
      auto* cost =
          new ceres::AutoDiffCostFunction<IntrinsicReprojection, 2, kIntrinsicsSize, kPoseSize>(
              new IntrinsicReprojection(usable[v].p_T[i], usable[v].uv[i], aspect));
      problem.AddResidualBlock(cost, new ceres::HuberLoss(options.huber_px), s.k.data(),
                               s.poses[v].data());
      residual_count += 2;
    }
  }
  std::vector<int> fixed;
  if (options.fix_aspect) fixed.push_back(0);
  if (options.fix_k3) fixed.push_back(8);
  if (!fixed.empty()) {
    problem.SetManifold(s.k.data(), new ceres::SubsetManifold(kIntrinsicsSize, fixed));
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.max_num_iterations = 100;
  solver_options.function_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-12;
  solver_options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    warnings.push_back("Ceres refinement failed: " + summary.message);
  }
  if (options.fix_aspect) s.k[0] = aspect * s.k[1];

  std::array<double, 9> stddev{};
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.null_space_rank = -1;
  ceres::Covariance covariance(cov_options);
  std::vector<std::pair<const double*, const double*>> blocks = {{s.k.data(), s.k.data()}};
  if (!covariance.Compute(blocks, &problem)) {
    warnings.push_back("intrinsics covariance is rank deficient; standard deviations unknown");
    return stddev;
  }
  Eigen::Matrix<double, 9, 9, Eigen::RowMajor> C;
  covariance.GetCovarianceBlock(s.k.data(), s.k.data(), C.data());
  const int free_params = static_cast<int>(kIntrinsicsSize - fixed.size() + 6 * usable.size());
  const double dof = std::max(1, residual_count - free_params);
  const double variance = 2.0 * summary.final_cost / dof;
  for (int i = 0; i < 9; ++i) stddev[i] = std::sqrt(std::max(0.0, C(i, i) * variance));
  if (options.fix_aspect) stddev[0] = aspect * stddev[1];
  return stddev;
}

std::string flagString(const IntrinsicOptions& options) {
  std::ostringstream out;
  out << "pinhole-radtan";
  if (options.fix_aspect) out << "|CALIB_FIX_ASPECT_RATIO";
  if (options.fix_k3) out << "|CALIB_FIX_K3";
  if (options.refine) out << "|ceres_huber_" << options.huber_px << "px";
  if (options.max_view_rms_px > 0.0) out << "|max_view_rms_" << options.max_view_rms_px << "px";
  return out.str();
}

}  // namespace

std::vector<CalibrationView> detectViews(const CalibrationTarget& target,
                                         const std::vector<std::string>& image_files,
                                         const TargetDetectorOptions& options,
                                         const ProgressFn& progress) {
  TargetDetector detector(target, options);
  std::vector<CalibrationView> views;
  for (std::size_t i = 0; i < image_files.size(); ++i) {
    const GrayImage image = loadGrayImage(image_files[i]);
    CalibrationView view;
    view.name = image_files[i];
    view.observation = detector.detect(image.view());
    if (progress) {
      std::ostringstream line;
      line << "[" << i + 1 << "/" << image_files.size() << "] "
           << std::filesystem::path(image_files[i]).filename().string() << ": ";
      if (view.observation)
        line << view.observation->uv.size() << " points";
      else
        line << "target not found, skipped";
      progress(line.str());
    }
    views.push_back(std::move(view));
  }
  return views;
}

IntrinsicResult calibrateIntrinsics(const CalibrationTarget& target,
                                    const std::vector<CalibrationView>& views,
                                    const IntrinsicOptions& options, const ProgressFn& progress) {
  IntrinsicResult result;
  result.flags = flagString(options);
  const std::vector<Eigen::Vector3d> points = target.points();
  int width = 0, height = 0;
  int found = 0;
  for (const CalibrationView& view : views) {
    IntrinsicViewResult vr;
    vr.name = view.name;
    if (!view.observation) {
      vr.status = "no target";
    } else {
      const TargetObservation& obs = *view.observation;
      if (width == 0) {
        width = obs.width;
        height = obs.height;
      } else if (obs.width != width || obs.height != height) {
        throw Error(view.name, "image size " + std::to_string(obs.width) + "x" +
                                   std::to_string(obs.height) + " differs from the first view's " +
                                   std::to_string(width) + "x" + std::to_string(height));
      }
      ++found;
      vr.point_count = static_cast<int>(obs.uv.size());
      vr.uv = obs.uv;
      vr.status = vr.point_count >= options.min_points_per_view ? "ok" : "too few points";
    }
    result.views.push_back(std::move(vr));
  }

  std::vector<bool> dropped(views.size(), false);
  Solution s;
  std::vector<UsableView> usable;
  for (int round = 0; round < 10; ++round) {
    usable.clear();
    for (std::size_t i = 0; i < views.size(); ++i) {
      if (result.views[i].status == "no target" || result.views[i].status == "too few points" ||
          dropped[i])
        continue;
      UsableView u;
      u.index = i;
      const TargetObservation& obs = *views[i].observation;
      for (std::size_t j = 0; j < obs.uv.size(); ++j) {
        u.p_T.push_back(points.at(obs.point_ids[j]));
        u.uv.push_back(obs.uv[j]);
      }
      usable.push_back(std::move(u));
    }
    if (static_cast<int>(usable.size()) < options.min_views) {
      int no_target = 0, too_few = 0, n_dropped = 0;
      for (std::size_t i = 0; i < views.size(); ++i) {
        no_target += result.views[i].status == "no target";
        too_few += result.views[i].status == "too few points";
        n_dropped += dropped[i];
      }
      std::ostringstream msg;
      msg << "only " << usable.size() << " usable views of " << views.size() << " (target found in "
          << found << ", not found in " << no_target << ", too few points in " << too_few
          << ", dropped as outliers " << n_dropped << "); expected at least " << options.min_views;
      throw Error("calibrateIntrinsics", msg.str());
    }
    if (progress) {
      progress("cv::calibrateCamera on " + std::to_string(usable.size()) + " views" +
               (round > 0 ? " (after dropping outliers)" : ""));
    }
    s = solveOpenCv(usable, width, height, options);
    if (progress) progress("  OpenCV RMS " + std::to_string(s.opencv_rms) + " px");
    if (options.max_view_rms_px <= 0.0) break;
    // Per-view RMS of the OpenCV solution; drop those above the threshold and solve again.
    bool any = false;
    for (std::size_t v = 0; v < usable.size(); ++v) {
      double sum = 0.0;
      for (std::size_t i = 0; i < usable[v].p_T.size(); ++i) {
        double r[2];
        IntrinsicReprojection(usable[v].p_T[i], usable[v].uv[i], 0.0)(s.k.data(), s.poses[v].data(),
                                                                      r);
        sum += r[0] * r[0] + r[1] * r[1];
      }
      const double rms = std::sqrt(sum / usable[v].p_T.size());
      if (rms > options.max_view_rms_px) {
        dropped[usable[v].index] = true;
        any = true;
        if (progress) {
          progress("  dropping " + views[usable[v].index].name + ": RMS " + std::to_string(rms) +
                   " px > " + std::to_string(options.max_view_rms_px) + " px");
        }
      }
    }
    if (!any) break;
  }
  result.opencv_rms_px = s.opencv_rms;
  result.stddev = s.opencv_std;
  if (options.refine) {
    if (progress) progress("Ceres refinement (Huber " + std::to_string(options.huber_px) + " px)");
    result.stddev = refineCeres(usable, options, s, result.warnings);
    result.refined = true;
  }

  CameraModel& cam = result.camera;
  cam.width = width;
  cam.height = height;
  cam.fx = s.k[0];
  cam.fy = s.k[1];
  cam.cx = s.k[2];
  cam.cy = s.k[3];
  cam.distortion = {s.k[4], s.k[5], s.k[6], s.k[7], s.k[8]};

  double total = 0.0;
  int total_points = 0;
  std::vector<double> view_rms;
  for (std::size_t v = 0; v < usable.size(); ++v) {
    IntrinsicViewResult& vr = result.views[usable[v].index];
    vr.used = true;
    vr.T_C_T = calib_detail::vectorToPose(s.poses[v].data());
    double sum = 0.0;
    for (std::size_t i = 0; i < usable[v].p_T.size(); ++i) {
      double r[2];
      IntrinsicReprojection(usable[v].p_T[i], usable[v].uv[i], 0.0)(s.k.data(), s.poses[v].data(),
                                                                    r);
      vr.residual.emplace_back(-r[0], -r[1]);
      sum += r[0] * r[0] + r[1] * r[1];
    }
    total += sum;
    total_points += static_cast<int>(usable[v].p_T.size());
    vr.rms_px = std::sqrt(sum / usable[v].p_T.size());
    view_rms.push_back(vr.rms_px);
  }
  for (std::size_t i = 0; i < views.size(); ++i)
    if (dropped[i]) result.views[i].status = "dropped";
  result.used_views = static_cast<int>(usable.size());
  result.rms_px = std::sqrt(total / std::max(1, total_points));
  std::vector<double> sorted = view_rms;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (IntrinsicViewResult& vr : result.views) {
    if (vr.used && vr.rms_px > options.outlier_factor * median) {
      vr.status = "outlier";
      result.warnings.push_back(vr.name + ": view RMS " + std::to_string(vr.rms_px) +
                                " px is over " + std::to_string(options.outlier_factor) +
                                " x the median; drop it with --max-view-rms");
    }
  }
  if (progress) {
    std::ostringstream line;
    line << "done: RMS " << result.rms_px << " px over " << result.used_views << " views, fx "
         << cam.fx << " fy " << cam.fy << " cx " << cam.cx << " cy " << cam.cy;
    progress(line.str());
  }
  return result;
}

}  // namespace samfov
