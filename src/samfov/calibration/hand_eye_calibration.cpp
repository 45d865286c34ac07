#include "samfov/calibration/hand_eye_calibration.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "samfov/calibration/reprojection.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/rotation.hpp"

namespace samfov {
namespace {

using calib_detail::kIntrinsicsSize;

constexpr double kDeg = M_PI / 180.0;

/// Reprojection of one target point: p_C = X^-1 A Y p_T, with X = X0 Exp(dx), Y = Y0 Exp(dy)
/// and the view's robot pose corrected by dv: T_B_H' = T_B_H Exp(dv) (rotation perturbed on the
/// right, translation added), so the covariance is directly in the convention of
/// HandEyeResult::X_sigma. A = T_B_H'^-1 (eye-in-hand) or T_B_H' (eye-to-hand). Residuals are
/// divided by pixel_sigma.
struct HandEyeReprojection {
  HandEyeReprojection(const Eigen::Vector3d& p_T, const Eigen::Vector2d& uv,
                      const Eigen::Isometry3d& T_B_H, bool eye_in_hand, const Eigen::Isometry3d& X0,
                      const Eigen::Isometry3d& Y0, const std::array<double, kIntrinsicsSize>& k,
                      double pixel_sigma)
      : p_T(p_T),
        uv(uv),
        T_B_H(T_B_H),
        eye_in_hand(eye_in_hand),
        X0(X0),
        Y0(Y0),
        k(k),
        pixel_sigma(pixel_sigma) {}

  template <typename T>
  using Vec3 = Eigen::Matrix<T, 3, 1>;

  /// R0 Exp(d[0..2]) p + t0 + d[3..5].
  template <typename T>
  static Vec3<T> perturbed(const Eigen::Isometry3d& T0, const T* d, const Vec3<T>& p) {
    const T in[3] = {p.x(), p.y(), p.z()};
    T out[3];
    ceres::AngleAxisRotatePoint(d, in, out);
    return T0.linear().cast<T>() * Vec3<T>(out[0], out[1], out[2]) + T0.translation().cast<T>() +
           Vec3<T>(d[3], d[4], d[5]);
  }
  /// Inverse of perturbed.
  template <typename T>
  static Vec3<T> perturbedInverse(const Eigen::Isometry3d& T0, const T* d, const Vec3<T>& p) {
    const Vec3<T> q = T0.linear().transpose().cast<T>() *
                      (p - T0.translation().cast<T>() - Vec3<T>(d[3], d[4], d[5]));
    const T minus_r[3] = {-d[0], -d[1], -d[2]};
    const T in[3] = {q.x(), q.y(), q.z()};
    T out[3];
    ceres::AngleAxisRotatePoint(minus_r, in, out);
    return Vec3<T>(out[0], out[1], out[2]);
  }

  template <typename T>
  bool operator()(const T* dx, const T* dy, const T* dv, T* residual) const {
    const Vec3<T> p_Y = perturbed(Y0, dy, Vec3<T>(T(p_T.x()), T(p_T.y()), T(p_T.z())));
    // p_Y is in B (eye-in-hand) or in H (eye-to-hand); carry it into X's parent frame.
    const Vec3<T> p_X = eye_in_hand ? perturbedInverse(T_B_H, dv, p_Y) : perturbed(T_B_H, dv, p_Y);
    const Vec3<T> p = perturbedInverse(X0, dx, p_X);
    if (!(p.z() > T(1e-6))) {
      residual[0] = T(1e3);
      residual[1] = T(1e3);
      return true;
    }
    T kk[kIntrinsicsSize];
    for (int i = 0; i < kIntrinsicsSize; ++i) kk[i] = T(k[i]);
    const T p_C[3] = {p.x(), p.y(), p.z()};
    T proj[2];
    calib_detail::projectRadtan(kk, p_C, proj);
    residual[0] = (proj[0] - T(uv.x())) / T(pixel_sigma);
    residual[1] = (proj[1] - T(uv.y())) / T(pixel_sigma);
    return true;
  }

  Eigen::Vector3d p_T;
  Eigen::Vector2d uv;
  Eigen::Isometry3d T_B_H;
  bool eye_in_hand;
  Eigen::Isometry3d X0, Y0;
  std::array<double, kIntrinsicsSize> k;
  double pixel_sigma;
};

/// Prior on a view's robot pose correction: dv / sigma (rotation rad, translation m).
struct RobotPosePrior {
  RobotPosePrior(double rotation_sigma, double translation_sigma)
      : rotation_sigma(rotation_sigma), translation_sigma(translation_sigma) {}
  template <typename T>
  bool operator()(const T* dv, T* residual) const {
    for (int i = 0; i < 3; ++i) {
      residual[i] = dv[i] / T(rotation_sigma);
      residual[3 + i] = dv[3 + i] / T(translation_sigma);
    }
    return true;
  }
  double rotation_sigma, translation_sigma;
};

struct UsedView {
  std::size_t index;
  Eigen::Isometry3d T_B_H;
  bool eye_in_hand = true;
  std::vector<Eigen::Vector3d> p_T;
  std::vector<Eigen::Vector2d> uv;
  Eigen::Isometry3d A;      // p_C = X^-1 A Y p_T
  Eigen::Isometry3d T_C_T;  // PnP
};

Eigen::Isometry3d applyPerturbation(const Eigen::Isometry3d& T0, const double* d) {
  Eigen::Isometry3d T = T0;
  const Eigen::Vector3d r(d[0], d[1], d[2]);
  T.linear() = T0.linear() * rotationFromThetaU(r);
  T.translation() = T0.translation() + Eigen::Vector3d(d[3], d[4], d[5]);
  return T;
}

std::array<double, kIntrinsicsSize> intrinsicsOf(const CameraModel& cam) {
  return {cam.fx,
          cam.fy,
          cam.cx,
          cam.cy,
          cam.distortion[0],
          cam.distortion[1],
          cam.distortion[2],
          cam.distortion[3],
          cam.distortion[4]};
}

Eigen::Vector2d reproject(const UsedView& v, std::size_t i, const Eigen::Isometry3d& X,
                          const Eigen::Isometry3d& Y, const std::array<double, 9>& k) {
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  double r[2];
  HandEyeReprojection(v.p_T[i], v.uv[i], v.T_B_H, v.eye_in_hand, X, Y, k, 1.0)(zero, zero, zero, r);
  return {r[0], r[1]};
}

double rmsOf(const std::vector<UsedView>& used, const Eigen::Isometry3d& X,
             const Eigen::Isometry3d& Y, const std::array<double, 9>& k) {
  double sum = 0.0;
  int n = 0;
  for (const UsedView& v : used) {
    for (std::size_t i = 0; i < v.p_T.size(); ++i, ++n)
      sum += reproject(v, i, X, Y, k).squaredNorm();
  }
  return std::sqrt(sum / std::max(1, n));
}

/// Chordal L2 mean of rotations (eigenvector of the summed quaternion outer products) and the
/// arithmetic mean of translations.
Eigen::Isometry3d meanPose(const std::vector<Eigen::Isometry3d>& poses) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const auto& T : poses) {
    const Eigen::Quaterniond q(T.rotation());
    const Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
    M += v * v.transpose();
    t += T.translation();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(M);
  const Eigen::Vector4d v = eig.eigenvectors().col(3);
  Eigen::Isometry3d mean = Eigen::Isometry3d::Identity();
  mean.linear() = Eigen::Quaterniond(v[0], v[1], v[2], v[3]).normalized().toRotationMatrix();
  mean.translation() = t / static_cast<double>(std::max<std::size_t>(1, poses.size()));
  return mean;
}

cv::HandEyeCalibrationMethod cvMethod(HandEyeMethod m) {
  switch (m) {
    case HandEyeMethod::kPark:
      return cv::CALIB_HAND_EYE_PARK;
    case HandEyeMethod::kTsai:
      return cv::CALIB_HAND_EYE_TSAI;
    case HandEyeMethod::kHoraud:
      return cv::CALIB_HAND_EYE_HORAUD;
    case HandEyeMethod::kAndreff:
      return cv::CALIB_HAND_EYE_ANDREFF;
    case HandEyeMethod::kDaniilidis:
      return cv::CALIB_HAND_EYE_DANIILIDIS;
  }
  return cv::CALIB_HAND_EYE_PARK;
}

ClosedFormResult closedForm(HandEyeMethod method, const std::vector<UsedView>& used,
                            const std::array<double, 9>& k) {
  ClosedFormResult cf;
  cf.method = method;
  std::vector<cv::Mat> R_g2b, t_g2b, R_t2c, t_t2c;
  for (const UsedView& v : used) {
    const Eigen::Isometry3d A_inv = v.A.inverse();  // the "gripper2base" of OpenCV's AX = XB
    cv::Mat R, t, Rc, tc;
    cv::eigen2cv(Eigen::Matrix3d(A_inv.linear()), R);
    cv::eigen2cv(Eigen::Vector3d(A_inv.translation()), t);
    cv::eigen2cv(Eigen::Matrix3d(v.T_C_T.linear()), Rc);
    cv::eigen2cv(Eigen::Vector3d(v.T_C_T.translation()), tc);
    R_g2b.push_back(R);
    t_g2b.push_back(t);
    R_t2c.push_back(Rc);
    t_t2c.push_back(tc);
  }
  cv::Mat R_X, t_X;
  try {
    cv::calibrateHandEye(R_g2b, t_g2b, R_t2c, t_t2c, R_X, t_X, cvMethod(method));
  } catch (const cv::Exception&) {
    return cf;
  }
  if (R_X.empty() || !cv::checkRange(R_X) || !cv::checkRange(t_X)) return cf;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(R_X, R);
  cv::cv2eigen(t_X, t);
  // Project onto SO(3): some methods return slightly non-orthogonal matrices.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) return cf;
  cf.X = makePose(R, t);
  std::vector<Eigen::Isometry3d> Y_i;
  for (const UsedView& v : used) Y_i.push_back(v.A.inverse() * cf.X * v.T_C_T);
  cf.Y = meanPose(Y_i);
  cf.rms_px = rmsOf(used, cf.X, cf.Y, k);
  cf.ok = std::isfinite(cf.rms_px);
  return cf;
}

struct Refinement {
  Eigen::Isometry3d X, Y;
  double cost = 0.0;
  bool usable = false;
  Vector6 X_sigma = Vector6::Zero(), Y_sigma = Vector6::Zero();
  bool covariance_ok = false;
  std::vector<Vector6> robot_corrections;  // per used view
};

/// Noise model of the refinement.
struct NoiseModel {
  double pixel_sigma = 0.5;
  double huber_px = 1.0;
  double robot_rotation_sigma = 0.0;     // rad; 0: robot poses exact
  double robot_translation_sigma = 0.0;  // m
  bool robotNoise() const { return robot_rotation_sigma > 0.0 && robot_translation_sigma > 0.0; }
};

/// Builds the problem about (X, Y) with perturbation blocks dx, dy, dv (all zero on entry).
int buildProblem(ceres::Problem& problem, const std::vector<UsedView>& used,
                 const Eigen::Isometry3d& X, const Eigen::Isometry3d& Y,
                 const std::array<double, 9>& k, const NoiseModel& noise, double* dx, double* dy,
                 std::vector<std::array<double, 6>>& dv) {
  int residuals = 0;
  for (std::size_t j = 0; j < used.size(); ++j) {
    const UsedView& v = used[j];
    for (std::size_t i = 0; i < v.p_T.size(); ++i) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<HandEyeReprojection, 2, 6, 6, 6>(new HandEyeReprojection(
              v.p_T[i], v.uv[i], v.T_B_H, v.eye_in_hand, X, Y, k, noise.pixel_sigma)),
          new ceres::HuberLoss(noise.huber_px / noise.pixel_sigma), dx, dy, dv[j].data());
      residuals += 2;
    }
    if (noise.robotNoise()) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<RobotPosePrior, 6, 6>(
              new RobotPosePrior(noise.robot_rotation_sigma, noise.robot_translation_sigma)),
          nullptr, dv[j].data());
      residuals += 6;
    } else {
      problem.SetParameterBlockConstant(dv[j].data());
    }
  }
  return residuals;
}

Refinement refine(const std::vector<UsedView>& used, const Eigen::Isometry3d& X0,
                  const Eigen::Isometry3d& Y0, const std::array<double, 9>& k,
                  const NoiseModel& noise, bool with_covariance) {
  Refinement out;
  out.X = X0;
  out.Y = Y0;
  std::vector<std::array<double, 6>> dv_total(used.size(), std::array<double, 6>{});
  // Re-linearise a few times so the perturbations end at 0 about the estimate; the covariance
  // is then in the tangent space at the estimate. Robot corrections are solved afresh each pass.
  for (int pass = 0; pass < 3; ++pass) {
    double dx[6] = {0, 0, 0, 0, 0, 0};
    double dy[6] = {0, 0, 0, 0, 0, 0};
    std::vector<std::array<double, 6>> dv(used.size(), std::array<double, 6>{});
    ceres::Problem problem;
    const int residuals = buildProblem(problem, used, out.X, out.Y, k, noise, dx, dy, dv);
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 200;
    options.function_tolerance = 1e-14;
    options.gradient_tolerance = 1e-14;
    options.parameter_tolerance = 1e-14;
    options.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    out.usable = summary.IsSolutionUsable();
    out.X = applyPerturbation(out.X, dx);
    out.Y = applyPerturbation(out.Y, dy);
    out.cost = summary.final_cost;
    out.robot_corrections.clear();
    for (const auto& d : dv) out.robot_corrections.push_back(Vector6(d.data()));
    const bool last = pass == 2 || (summary.iterations.size() <= 2 && pass > 0);
    if (!last) continue;
    if (with_covariance) {
      double zx[6] = {0, 0, 0, 0, 0, 0};
      double zy[6] = {0, 0, 0, 0, 0, 0};
      std::vector<std::array<double, 6>> zv = dv;  // corrections at their optimum
      ceres::Problem at_solution;
      buildProblem(at_solution, used, out.X, out.Y, k, noise, zx, zy, zv);
      ceres::Covariance::Options cov_options;
      cov_options.algorithm_type = ceres::DENSE_SVD;
      cov_options.null_space_rank = -1;
      ceres::Covariance covariance(cov_options);
      std::vector<std::pair<const double*, const double*>> blocks = {{zx, zx}, {zy, zy}};
      if (covariance.Compute(blocks, &at_solution)) {
        Eigen::Matrix<double, 6, 6, Eigen::RowMajor> Cx, Cy;
        covariance.GetCovarianceBlock(zx, zx, Cx.data());
        covariance.GetCovarianceBlock(zy, zy, Cy.data());
        // A-posteriori variance factor: chi^2 / dof of the whitened residuals.
        const int params = 12 + (noise.robotNoise() ? 6 * static_cast<int>(used.size()) : 0);
        const double variance = 2.0 * out.cost / std::max(1, residuals - params);
        for (int i = 0; i < 6; ++i) {
          out.X_sigma[i] = std::sqrt(std::max(0.0, Cx(i, i) * variance));
          out.Y_sigma[i] = std::sqrt(std::max(0.0, Cy(i, i) * variance));
        }
        out.covariance_ok = true;
      }
    }
    break;
  }
  return out;
}

/// Counts the rotation axes, at least `min_sep` apart, of the relative motions that rotate more
/// than `min_angle` (both in rad). Returns the number of rotating pairs in `rotating_pairs`.
int distinctRotationAxes(const std::vector<UsedView>& used, double min_angle, double min_sep,
                         int* rotating_pairs) {
  std::vector<Eigen::Vector3d> axes;
  *rotating_pairs = 0;
  for (std::size_t i = 0; i < used.size(); ++i) {
    for (std::size_t j = i + 1; j < used.size(); ++j) {
      const Eigen::AngleAxisd rel(
          Eigen::Matrix3d(used[i].A.linear() * used[j].A.linear().transpose()));
      if (rel.angle() < min_angle) continue;
      ++*rotating_pairs;
      bool known = false;
      for (const auto& a : axes) {
        const double c = std::min(1.0, std::abs(a.dot(rel.axis())));
        if (std::acos(c) < min_sep) known = true;
      }
      if (!known) axes.push_back(rel.axis());
    }
  }
  return static_cast<int>(axes.size());
}

}  // namespace

std::string handEyeMethodName(HandEyeMethod method) {
  switch (method) {
    case HandEyeMethod::kPark:
      return "park";
    case HandEyeMethod::kTsai:
      return "tsai";
    case HandEyeMethod::kHoraud:
      return "horaud";
    case HandEyeMethod::kAndreff:
      return "andreff";
    case HandEyeMethod::kDaniilidis:
      return "daniilidis";
  }
  return "park";
}

HandEyeMethod parseHandEyeMethod(const std::string& name, const std::string& where) {
  for (HandEyeMethod m : {HandEyeMethod::kPark, HandEyeMethod::kTsai, HandEyeMethod::kHoraud,
                          HandEyeMethod::kAndreff, HandEyeMethod::kDaniilidis}) {
    if (handEyeMethodName(m) == name) return m;
  }
  throw Error(where,
              "unknown method '" + name + "' (expected park, tsai, horaud, andreff or daniilidis)");
}

Vector6 poseDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  Vector6 d;
  d.head<3>() = thetaUFromRotation(b.linear().transpose() * a.linear());
  d.tail<3>() = a.translation() - b.translation();
  return d;
}

HandEyeResult calibrateHandEye(const CalibrationTarget& target, const CameraModel& camera,
                               const std::vector<HandEyeView>& views, const HandEyeOptions& options,
                               const ProgressFn& progress) {
  HandEyeResult result;
  result.setup = options.setup;
  result.method = options.method;
  const std::array<double, 9> k = intrinsicsOf(camera);
  cv::Mat K = (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat dist = (cv::Mat_<double>(1, 5) << k[4], k[5], k[6], k[7], k[8]);
  const std::vector<Eigen::Vector3d> points = target.points();

  std::vector<UsedView> used;
  for (std::size_t i = 0; i < views.size(); ++i) {
    HandEyeViewResult vr;
    vr.name = views[i].name;
    if (!views[i].observation) {
      vr.status = "no target";
    } else if (views[i].observation->uv.size() < 4) {
      vr.status = "too few points";
    } else {
      const TargetObservation& obs = *views[i].observation;
      UsedView u;
      u.index = i;
      std::vector<cv::Point3d> obj;
      std::vector<cv::Point2d> img;
      for (std::size_t j = 0; j < obs.uv.size(); ++j) {
        u.p_T.push_back(points.at(obs.point_ids[j]));
        u.uv.push_back(obs.uv[j]);
        obj.emplace_back(u.p_T.back().x(), u.p_T.back().y(), u.p_T.back().z());
        img.emplace_back(obs.uv[j].x(), obs.uv[j].y());
      }
      // Planar PnP (IPPE gives both solutions of the planar ambiguity, best first), then LM.
      std::vector<cv::Mat> rvecs, tvecs;
      cv::Mat rvec, tvec;
      try {
        cv::solvePnPGeneric(obj, img, K, dist, rvecs, tvecs, false, cv::SOLVEPNP_IPPE);
      } catch (const cv::Exception&) {
        rvecs.clear();
      }
      if (rvecs.empty()) {
        vr.status = "pnp failed";
        result.views.push_back(vr);
        continue;
      }
      rvec = rvecs[0];
      tvec = tvecs[0];
      cv::solvePnPRefineLM(obj, img, K, dist, rvec, tvec);
      cv::Mat R;
      cv::Rodrigues(rvec, R);
      Eigen::Matrix3d R_e;
      Eigen::Vector3d t_e;
      cv::cv2eigen(R, R_e);
      cv::cv2eigen(tvec, t_e);
      u.T_C_T = makePose(R_e, t_e);
      u.T_B_H = views[i].T_B_H;
      u.eye_in_hand = options.setup == HandEyeSetup::kEyeInHand;
      u.A = u.eye_in_hand ? views[i].T_B_H.inverse() : views[i].T_B_H;
      std::vector<cv::Point2d> proj;
      cv::projectPoints(obj, rvec, tvec, K, dist, proj);
      double sum = 0.0;
      for (std::size_t j = 0; j < img.size(); ++j) {
        const double du = proj[j].x - img[j].x, dv = proj[j].y - img[j].y;
        sum += du * du + dv * dv;
      }
      vr.pnp_rms_px = std::sqrt(sum / img.size());
      vr.status = "ok";
      vr.used = true;
      vr.uv = u.uv;
      used.push_back(std::move(u));
    }
    result.views.push_back(std::move(vr));
  }
  result.used_views = static_cast<int>(used.size());
  if (used.size() < 3) {
    throw Error("calibrateHandEye", "the target was found in only " + std::to_string(used.size()) +
                                        " of " + std::to_string(views.size()) +
                                        " views; expected at least 3");
  }
  int rotating_pairs = 0;
  result.distinct_rotation_axes =
      distinctRotationAxes(used, options.min_rotation_deg * kDeg,
                           options.min_axis_separation_deg * kDeg, &rotating_pairs);
  if (rotating_pairs == 0) {
    throw Error("calibrateHandEye",
                "all " + std::to_string(used.size()) +
                    " views are degenerate: no pair of robot poses rotates by more than " +
                    std::to_string(options.min_rotation_deg) + " deg");
  }
  if (result.distinct_rotation_axes < 2) {
    result.warnings.push_back(
        "degenerate motion: the relative rotations share one axis (within " +
        std::to_string(options.min_axis_separation_deg) +
        " deg); the translation along it is not observable. Rotate about at least two axes.");
  }
  if (progress) {
    progress(std::to_string(used.size()) + " views with the target, " +
             std::to_string(rotating_pairs) + " rotating pose pairs, " +
             std::to_string(result.distinct_rotation_axes) + " distinct rotation axes");
  }

  // Closed forms: the requested method first, then the others as alternative starts.
  std::vector<HandEyeMethod> methods = {options.method};
  for (HandEyeMethod m : {HandEyeMethod::kPark, HandEyeMethod::kTsai, HandEyeMethod::kHoraud,
                          HandEyeMethod::kAndreff, HandEyeMethod::kDaniilidis}) {
    if (m != options.method) methods.push_back(m);
  }
  for (HandEyeMethod m : methods) {
    ClosedFormResult cf = closedForm(m, used, k);
    if (progress) {
      progress("closed form " + handEyeMethodName(m) + ": " +
               (cf.ok ? "RMS " + std::to_string(cf.rms_px) + " px" : std::string("failed")));
    }
    result.closed_forms.push_back(cf);
  }
  const ClosedFormResult& requested = result.closed_forms.front();
  if (!requested.ok && !options.multi_start) {
    throw Error("calibrateHandEye", "closed form " + handEyeMethodName(options.method) +
                                        " failed on these views" +
                                        (result.warnings.empty() ? "" : "; " + result.warnings[0]));
  }
  result.X = requested.X;
  result.Y = requested.Y;
  result.rms_px = requested.rms_px;
  result.best_start = options.method;

  NoiseModel noise;
  noise.pixel_sigma = options.pixel_sigma_px;
  noise.huber_px = options.huber_px;
  noise.robot_rotation_sigma = options.robot_rotation_sigma_deg * kDeg;
  noise.robot_translation_sigma = options.robot_translation_sigma_m;
  if (options.refine) {
    double best_cost = std::numeric_limits<double>::infinity();
    Refinement best;
    for (ClosedFormResult& cf : result.closed_forms) {
      const bool is_requested = cf.method == options.method;
      if (!cf.ok || (!options.multi_start && !is_requested)) continue;
      const Refinement r = refine(used, cf.X, cf.Y, k, noise, false);
      cf.X_refined = r.X;
      cf.refined_rms_px = rmsOf(used, r.X, r.Y, k);
      if (progress) {
        progress("refined from " + handEyeMethodName(cf.method) + ": RMS " +
                 std::to_string(cf.refined_rms_px) + " px");
      }
      if (r.usable && r.cost < best_cost - 1e-12) {
        best_cost = r.cost;
        best = r;
        result.best_start = cf.method;
      }
    }
    if (!std::isfinite(best_cost)) {
      throw Error("calibrateHandEye", "every closed-form start failed; check poses and target");
    }
    // Final polish with the covariance.
    best = refine(used, best.X, best.Y, k, noise, true);
    result.X = best.X;
    result.Y = best.Y;
    result.X_sigma = best.X_sigma;
    result.Y_sigma = best.Y_sigma;
    result.refined = true;
    for (std::size_t j = 0; j < used.size(); ++j) {
      result.views[used[j].index].robot_correction = best.robot_corrections[j];
    }
    if (!best.covariance_ok) {
      result.warnings.push_back("refinement covariance is rank deficient; 3-sigma bounds unknown");
    }
  } else if (!requested.ok) {
    throw Error("calibrateHandEye", "closed form " + handEyeMethodName(options.method) +
                                        " failed on these views" +
                                        (result.warnings.empty() ? "" : "; " + result.warnings[0]));
  }

  // Final residuals, closed-form residuals and consistency.
  double sum = 0.0;
  int n = 0;
  std::vector<double> rot_err, trans_err;
  for (const UsedView& v : used) {
    HandEyeViewResult& vr = result.views[v.index];
    double view_sum = 0.0, cf_sum = 0.0;
    for (std::size_t i = 0; i < v.p_T.size(); ++i) {
      const Eigen::Vector2d r = reproject(v, i, result.X, result.Y, k);
      vr.residual.push_back(-r);
      view_sum += r.squaredNorm();
      if (requested.ok) cf_sum += reproject(v, i, requested.X, requested.Y, k).squaredNorm();
    }
    sum += view_sum;
    n += static_cast<int>(v.p_T.size());
    vr.rms_px = std::sqrt(view_sum / v.p_T.size());
    vr.closed_form_rms_px = std::sqrt(cf_sum / v.p_T.size());
    const Eigen::Isometry3d Y_i = v.A.inverse() * result.X * v.T_C_T;
    rot_err.push_back(rotationAngle(result.Y.linear().transpose() * Y_i.linear()));
    trans_err.push_back((Y_i.translation() - result.Y.translation()).norm());
  }
  result.rms_px = std::sqrt(sum / std::max(1, n));
  double r2 = 0.0, t2 = 0.0;
  for (std::size_t i = 0; i < rot_err.size(); ++i) {
    r2 += rot_err[i] * rot_err[i];
    t2 += trans_err[i] * trans_err[i];
    result.consistency.rotation_max_deg =
        std::max(result.consistency.rotation_max_deg, rot_err[i] / kDeg);
    result.consistency.translation_max_m =
        std::max(result.consistency.translation_max_m, trans_err[i]);
  }
  result.consistency.rotation_rms_deg = std::sqrt(r2 / rot_err.size()) / kDeg;
  result.consistency.translation_rms_m = std::sqrt(t2 / trans_err.size());
  if (progress) {
    std::ostringstream line;
    line << "done: RMS " << result.rms_px << " px (closed form "
         << handEyeMethodName(options.method) << ": " << requested.rms_px
         << " px), kept the refinement started from " << handEyeMethodName(result.best_start);
    progress(line.str());
  }
  return result;
}

}  // namespace samfov
