#include "samfov/perception/hole_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include <opencv2/imgproc.hpp>

namespace samfov {
namespace {

ImageEllipse fromRotatedRect(const cv::RotatedRect& r) {
  ImageEllipse e;
  e.center = {r.center.x, r.center.y};
  double a = r.size.width, b = r.size.height, angle = r.angle * M_PI / 180.0;
  if (b > a) {
    std::swap(a, b);
    angle += M_PI / 2.0;
  }
  e.major_px = a;
  e.minor_px = b;
  e.angle_rad = std::remainder(angle, M_PI);
  return e;
}

/// Distance of a point to an ellipse, approximated by the algebraic distance scaled to pixels.
double ellipseDistance(const ImageEllipse& e, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = p - e.center;
  const double c = std::cos(e.angle_rad), s = std::sin(e.angle_rad);
  const double x = c * d.x() + s * d.y(), y = -s * d.x() + c * d.y();
  const double a = 0.5 * e.major_px, b = 0.5 * e.minor_px;
  const double r = std::sqrt(x * x / (a * a) + y * y / (b * b));
  return (r - 1.0) * std::sqrt(a * b);
}

double sampleBilinear(const GrayImageView& im, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= im.width || y0 + 1 >= im.height) return -1.0;
  const double fx = x - x0, fy = y - y0;
  const auto at = [&](int xx, int yy) { return static_cast<double>(im.data[yy * im.stride + xx]); };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

/// Sub-pixel mouth edge: along rays from the centre, where the intensity first crosses half-way
/// between the dark inside and the bright surroundings. Returns false if too few edges are found.
bool refineEdges(const GrayImageView& im, const ImageEllipse& coarse, int rays,
                 ImageEllipse* refined, double* rms, double* inlier_fraction) {
  const double inside = sampleBilinear(im, coarse.center.x(), coarse.center.y());
  std::vector<cv::Point2f> edge;
  const double c = std::cos(coarse.angle_rad), s = std::sin(coarse.angle_rad);
  for (int i = 0; i < rays; ++i) {
    const double t = 2.0 * M_PI * i / rays;
    // Point on the coarse ellipse, and the ray from the centre through it.
    const Eigen::Vector2d local(0.5 * coarse.major_px * std::cos(t),
                                0.5 * coarse.minor_px * std::sin(t));
    const Eigen::Vector2d on(c * local.x() - s * local.y(), s * local.x() + c * local.y());
    const double radius = on.norm();
    if (radius < 1.0) continue;
    const Eigen::Vector2d dir = on / radius;
    // Profile from 0.5 r to 1.5 r (+3 px) in 0.25 px steps.
    const double r0 = 0.5 * radius, r1 = 1.5 * radius + 3.0;
    std::vector<double> profile;
    for (double r = r0; r <= r1; r += 0.25) {
      const Eigen::Vector2d p = coarse.center + r * dir;
      profile.push_back(sampleBilinear(im, p.x(), p.y()));
    }
    if (profile.empty() || *std::min_element(profile.begin(), profile.end()) < 0.0) continue;
    // The bright level just outside the mouth: the maximum beyond the coarse edge.
    const double outside = *std::max_element(profile.begin() + profile.size() / 2, profile.end());
    const double dark =
        std::min(inside, *std::min_element(profile.begin(), profile.begin() + profile.size() / 2));
    if (outside - dark < 20.0) continue;
    // The mouth edge is the first steep rise from the dark inside: the gradient maximum after
    // the profile passes 30% of the way to the surroundings, refined by a parabola. (A level
    // crossing would be pulled outwards by the rim's grey.)
    const double start_level = dark + 0.3 * (outside - dark);
    std::size_t k0 = 0;
    while (k0 < profile.size() && profile[k0] < start_level) ++k0;
    if (k0 == 0 || k0 + 2 >= profile.size()) continue;
    auto gradient = [&](std::size_t k) { return profile[k + 1] - profile[k - 1]; };
    std::size_t peak = k0;
    const std::size_t search_begin = std::max<std::size_t>(1, k0 >= 8 ? k0 - 8 : 1);
    const std::size_t search_end = std::min(profile.size() - 2, k0 + 8);
    double best_gradient = -1.0;
    for (std::size_t k = search_begin; k <= search_end; ++k) {
      if (gradient(k) > best_gradient) {
        best_gradient = gradient(k);
        peak = k;
      }
    }
    if (peak <= 1 || peak + 2 >= profile.size()) continue;
    const double gm = gradient(peak - 1), g0 = gradient(peak), gp = gradient(peak + 1);
    const double denom = gm - 2.0 * g0 + gp;
    const double delta =
        std::abs(denom) > 1e-9 ? std::clamp(0.5 * (gm - gp) / denom, -0.5, 0.5) : 0.0;
    const double r = r0 + 0.25 * (static_cast<double>(peak) + delta);
    const Eigen::Vector2d p = coarse.center + r * dir;
    edge.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  if (static_cast<int>(edge.size()) < std::max(8, rays / 2)) return false;
  ImageEllipse fit = fromRotatedRect(cv::fitEllipse(edge));
  // One pass of outlier rejection (edges of the rim or of an occluder).
  std::vector<cv::Point2f> kept;
  for (const auto& p : edge) {
    if (std::abs(ellipseDistance(fit, {p.x, p.y})) < 1.0) kept.push_back(p);
  }
  if (kept.size() >= 8 && kept.size() < edge.size()) fit = fromRotatedRect(cv::fitEllipse(kept));
  double sum = 0.0;
  for (const auto& p : kept) sum += std::pow(ellipseDistance(fit, {p.x, p.y}), 2);
  *rms = kept.empty() ? 0.0 : std::sqrt(sum / kept.size());
  *inlier_fraction = static_cast<double>(kept.size()) / edge.size();
  *refined = fit;
  return true;
}

/// Dark blobs of an 8-bit region, as candidate ellipses (in region coordinates).
std::vector<std::pair<ImageEllipse, double>> darkEllipses(const cv::Mat& region, double min_area) {
  cv::Mat blurred, binary;
  cv::GaussianBlur(region, blurred, cv::Size(3, 3), 0.8);
  cv::threshold(blurred, binary, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  std::vector<std::pair<ImageEllipse, double>> out;
  for (const auto& contour : contours) {
    if (contour.size() < 12) continue;
    const double area = std::abs(cv::contourArea(contour));
    if (area < min_area) continue;
    const ImageEllipse e = fromRotatedRect(cv::fitEllipse(contour));
    const double ellipse_area = M_PI * 0.25 * e.major_px * e.minor_px;
    if (ellipse_area <= 0.0) continue;
    const double fill = area / ellipse_area;  // 1 for a true ellipse
    if (fill < 0.8 || fill > 1.2) continue;
    out.emplace_back(e, fill);
  }
  return out;
}

Eigen::Vector3d intersectRayPlane(const Eigen::Vector3d& ray, const Eigen::Vector3d& p0,
                                  const Eigen::Vector3d& n) {
  const double t = n.dot(p0) / n.dot(ray);
  return t * ray;
}

Eigen::Vector2d ellipsePoint(const ImageEllipse& e, double t, double scale = 1.0) {
  const double c = std::cos(e.angle_rad), s = std::sin(e.angle_rad);
  const Eigen::Vector2d local(0.5 * scale * e.major_px * std::cos(t),
                              0.5 * scale * e.minor_px * std::sin(t));
  return e.center + Eigen::Vector2d(c * local.x() - s * local.y(), s * local.x() + c * local.y());
}

/// Point in a convex or concave quad (even-odd rule).
bool insideQuad(const std::array<Eigen::Vector2d, 4>& q, const Eigen::Vector2d& p) {
  bool inside = false;
  for (int i = 0, j = 3; i < 4; j = i++) {
    if ((q[i].y() > p.y()) != (q[j].y() > p.y()) &&
        p.x() < (q[j].x() - q[i].x()) * (p.y() - q[i].y()) / (q[j].y() - q[i].y()) + q[i].x())
      inside = !inside;
  }
  return inside;
}

/// An ellipse overlaps a tag quad: its centre or a point of its outline lies inside the quad.
bool onTag(const ImageEllipse& e, const std::vector<std::array<Eigen::Vector2d, 4>>& quads) {
  for (const auto& q : quads) {
    if (insideQuad(q, e.center)) return true;
    for (int i = 0; i < 8; ++i) {
      if (insideQuad(q, ellipsePoint(e, 2.0 * M_PI * i / 8))) return true;
    }
  }
  return false;
}

/// Largest standard deviation (px) of the predicted mouth centre in the image, from the box
/// pose covariance ([rotation in C; translation], see BoxPose) through d(uv)/d(p_C).
double predictedCentreSigmaPx(const CameraModel& cam, const BoxPose& box,
                              const Eigen::Vector3d& p_O) {
  const Eigen::Matrix<double, 6, 6>& S = box.covariance;
  if (!S.allFinite()) return 0.0;
  const Eigen::Vector3d r = box.T_C_O.linear() * p_O;
  Eigen::Matrix<double, 3, 6> A;
  A.leftCols<3>() << 0, r.z(), -r.y(), -r.z(), 0, r.x(), r.y(), -r.x(), 0;  // -[r]x
  A.rightCols<3>().setIdentity();
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J;
  if (!project(cam, box.T_C_O * p_O, &uv, &J)) return 0.0;
  const Eigen::Matrix2d S_uv = J * A * S * A.transpose() * J.transpose();
  const double largest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(S_uv).eigenvalues()(1);
  return std::sqrt(std::max(0.0, largest));
}

bool masked(const GrayImageView& mask, const Eigen::Vector2d& p) {
  const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
  if (x < 0 || y < 0 || x >= mask.width || y >= mask.height) return false;
  return mask.data[y * mask.stride + x] != 0;
}

/// The mouth's edge along rays from the predicted centre, near the predicted ellipse.
struct RimScan {
  int rays = 0;
  int masked = 0;  // rays whose predicted edge lies on the occlusion mask
  int seen = 0;    // rays with a dark-to-bright rise of at least the contrast near the edge
  std::vector<cv::Point2f> edges;
};

/// For each ray: the steepest rise within `band_px` of the predicted edge, kept if the profile
/// rises there by at least `min_contrast` from the dark side (inside) to the bright side (the
/// rim, `rim_ratio` of the radius wide), refined by a parabola through the gradient.
RimScan scanPredictedRim(const GrayImageView& im, const GrayImageView* mask,
                         const ImageEllipse& pred, double rim_ratio, double band_px, int rays,
                         double min_contrast) {
  RimScan scan;
  scan.rays = rays;
  constexpr double kStep = 0.25;
  for (int i = 0; i < rays; ++i) {
    const double t = 2.0 * M_PI * i / rays;
    const Eigen::Vector2d on = ellipsePoint(pred, t) - pred.center;
    const double rho = on.norm();
    if (rho < 1.0) continue;
    const Eigen::Vector2d dir = on / rho;
    if (mask != nullptr && masked(*mask, pred.center + on)) {
      ++scan.masked;
      continue;
    }
    const double r0 = std::max(0.3 * rho, rho - band_px - 2.0);
    const double r1 = rho * (1.0 + rim_ratio) + band_px + 1.0;
    std::vector<double> profile;
    bool outside_image = false;
    for (double r = r0; r <= r1; r += kStep) {
      const Eigen::Vector2d p = pred.center + r * dir;
      const double v = sampleBilinear(im, p.x(), p.y());
      if (v < 0.0) {
        outside_image = true;
        break;
      }
      profile.push_back(v);
    }
    if (outside_image || profile.size() < 8) continue;
    const auto index = [&](double r) {
      return static_cast<std::size_t>(
          std::clamp(std::lround((r - r0) / kStep), 1L, static_cast<long>(profile.size()) - 2));
    };
    const std::size_t k_begin = index(rho - band_px), k_end = index(rho + band_px);
    std::size_t peak = k_begin;
    double best = -1e9;
    for (std::size_t k = k_begin; k <= k_end; ++k) {
      const double g = profile[k + 1] - profile[k - 1];
      if (g > best) {
        best = g;
        peak = k;
      }
    }
    if (best <= 0.0) continue;
    // The rise: darkest within 2 px inside the edge to brightest within the rim outside it.
    const std::size_t reach_in = static_cast<std::size_t>(2.0 / kStep);
    const std::size_t reach_out = static_cast<std::size_t>((rho * rim_ratio + 1.0) / kStep) + 1;
    const double dark = *std::min_element(profile.begin() + (peak > reach_in ? peak - reach_in : 0),
                                          profile.begin() + peak + 1);
    const double bright = *std::max_element(
        profile.begin() + peak, profile.begin() + std::min(profile.size(), peak + reach_out + 1));
    // The dark side must be the mouth (the darkest inside the edge), not e.g. a grey rim inside
    // a larger predicted circle.
    const double mouth =
        *std::min_element(profile.begin(), profile.begin() + static_cast<long>(peak) + 1);
    if (bright - dark < min_contrast || dark - mouth > 0.25 * (bright - mouth)) continue;
    ++scan.seen;
    const auto gradient = [&](std::size_t k) { return profile[k + 1] - profile[k - 1]; };
    const double g0 = best;
    const double gm = peak >= 2 ? gradient(peak - 1) : g0;
    const double gp = peak + 2 < profile.size() ? gradient(peak + 1) : g0;
    const double denom = gm - 2.0 * g0 + gp;
    const double delta =
        std::abs(denom) > 1e-9 ? std::clamp(0.5 * (gm - gp) / denom, -0.5, 0.5) : 0.0;
    const double r = r0 + kStep * (static_cast<double>(peak) + delta);
    const Eigen::Vector2d p = pred.center + r * dir;
    scan.edges.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  return scan;
}

std::string percent(double fraction) {
  return std::to_string(static_cast<int>(std::lround(100.0 * fraction))) + "%";
}

std::string pixels(double px) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f px", px);
  return buf;
}

void setStatus(HoleDetection* out, HoleStatus status, std::string reason) {
  out->status = status;
  out->found = status == HoleStatus::kFound;
  out->reason = std::move(reason);
}

/// The hole where the box pose predicts it, or why not (see the file comment of the header).
HoleDetection detectAtPrediction(const CameraModel& cam, const Scene& scene,
                                 const GrayImageView& image, const BoxPose& box,
                                 const HoleDetectorOptions& options) {
  HoleDetection out;
  out.method = HoleMethod::kPredictedRoi;
  const Eigen::Isometry3d T_C_H = box.T_C_O * scene.T_O_H();
  const Eigen::Vector3d axis_C = T_C_H.linear().col(2);
  Eigen::Vector2d centre_uv;
  // The mouth must face the camera to be seen.
  if (axis_C.dot(T_C_H.translation()) >= 0.0) {
    setStatus(&out, HoleStatus::kNotFound, "the predicted mouth faces away from the camera");
    return out;
  }
  if (!project(cam, T_C_H.translation(), &centre_uv)) {
    setStatus(&out, HoleStatus::kNotFound, "the predicted hole is behind the camera");
    return out;
  }
  out.predicted = predictHoleEllipse(cam, scene, box.T_C_O);
  const ImageEllipse& pred = out.predicted;
  out.range_m = T_C_H.translation().norm();
  const double rim_ratio = 2.0 * scene.hole_rim_width_m / scene.hole_diameter_m;
  // The whole predicted rim must be in the image.
  for (int i = 0; i < 16; ++i) {
    const Eigen::Vector2d p = ellipsePoint(pred, 2.0 * M_PI * i / 16, 1.0 + rim_ratio);
    if (pred.major_px <= 0.0 || p.x() < 1.0 || p.y() < 1.0 || p.x() > image.width - 2.0 ||
        p.y() > image.height - 2.0) {
      setStatus(&out, HoleStatus::kNotFound, "the predicted hole is out of view");
      return out;
    }
  }
  if (pred.minor_px < 4.0) {
    setStatus(&out, HoleStatus::kNotFound,
              "the predicted mouth is too small to measure (" + pixels(pred.minor_px) + ")");
    return out;
  }
  // Centre tolerance (documented in HoleDetectorOptions).
  const double sigma_uv = predictedCentreSigmaPx(cam, box, scene.T_O_H().translation());
  const double px_per_m = std::sqrt(cam.fx * cam.fy) / T_C_H.translation().z();
  double tolerance = options.center_floor_px + options.center_sigma * sigma_uv + box.rms_px;
  tolerance = std::min({tolerance, options.max_center_offset * pred.major_px,
                        options.max_center_offset_m * px_per_m});
  out.center_tolerance_px = tolerance;

  const bool use_mask = options.occlusion_mask.data != nullptr &&
                        options.occlusion_mask.width == image.width &&
                        options.occlusion_mask.height == image.height;
  const RimScan scan =
      scanPredictedRim(image, use_mask ? &options.occlusion_mask : nullptr, pred, rim_ratio,
                       tolerance + 1.0, options.edge_rays, options.min_rim_contrast);
  out.rim_seen_fraction = static_cast<double>(scan.seen) / scan.rays;
  const double masked_fraction = static_cast<double>(scan.masked) / scan.rays;
  if (masked_fraction > options.max_masked_fraction) {
    setStatus(&out, HoleStatus::kOccluded,
              "the occlusion mask covers " + percent(masked_fraction) + " of the predicted rim");
    return out;
  }
  if (out.rim_seen_fraction < options.min_rim_seen_fraction) {
    setStatus(&out, HoleStatus::kOccluded,
              "the predicted rim is not seen (" + percent(out.rim_seen_fraction) +
                  " of the rays show the mouth's contrast)");
    return out;
  }
  const int min_edges =
      std::max(8, static_cast<int>(std::ceil(options.min_fit_fraction * options.edge_rays)));
  // A partly hidden rim (rays that do not see it) turns a failed fit into kOccluded. A wholly
  // visible rim is seen by all rays on renders and on the synthetic scenes.
  constexpr double kWholeRimSeen = 0.85;
  const bool partly_hidden = out.rim_seen_fraction < kWholeRimSeen;
  const auto reject = [&](const std::string& why) {
    setStatus(&out, partly_hidden ? HoleStatus::kOccluded : HoleStatus::kRejectedInconsistent,
              partly_hidden ? "the predicted rim is partly hidden (" +
                                  percent(out.rim_seen_fraction) + " seen) and " + why
                            : why);
    return out;
  };
  if (static_cast<int>(scan.edges.size()) < min_edges) return reject("too few edges to fit");
  ImageEllipse fit = fromRotatedRect(cv::fitEllipse(scan.edges));
  std::vector<cv::Point2f> kept;
  for (const auto& p : scan.edges) {
    if (std::abs(ellipseDistance(fit, {p.x, p.y})) < 1.0) kept.push_back(p);
  }
  if (static_cast<int>(kept.size()) < min_edges ||
      static_cast<double>(kept.size()) < options.min_inlier_fraction * scan.edges.size())
    return reject("the edges do not lie on one ellipse");
  if (kept.size() < scan.edges.size()) fit = fromRotatedRect(cv::fitEllipse(kept));
  double sum = 0.0;
  for (const auto& p : kept) sum += std::pow(ellipseDistance(fit, {p.x, p.y}), 2);
  out.ellipse = fit;
  out.edge_rms_px = std::sqrt(sum / kept.size());
  if (!(out.edge_rms_px <= options.max_edge_rms_px))
    return reject("the edges fit an ellipse only to " + pixels(out.edge_rms_px) + " rms");
  const double offset = (fit.center - pred.center).norm();
  if (!(offset <= tolerance)) {
    return reject("the ellipse is " + pixels(offset) + " from the prediction (tolerance " +
                  pixels(tolerance) + ")");
  }
  const auto size_ok = [&](double measured, double predicted) {
    return std::abs(measured - predicted) <= options.max_size_error * predicted + 1.0;
  };
  if (!size_ok(fit.major_px, pred.major_px) || !size_ok(fit.minor_px, pred.minor_px)) {
    return reject("the ellipse's size " + pixels(fit.major_px) + " x " + pixels(fit.minor_px) +
                  " differs from the predicted " + pixels(pred.major_px) + " x " +
                  pixels(pred.minor_px));
  }
  // A circle's projected centre is not its ellipse's centre; carry the model's offset over, then
  // intersect the ray with the top face.
  const Eigen::Vector2d bias = pred.center - centre_uv;
  const Eigen::Vector3d ray = unproject(cam, fit.center - bias);
  if (!(axis_C.dot(ray) < 0.0)) return reject("the ray does not meet the top face");
  out.center_C = intersectRayPlane(ray, T_C_H.translation(), axis_C);
  out.axis_C = axis_C;
  out.range_m = out.center_C.norm();
  setStatus(&out, HoleStatus::kFound, "");
  return out;
}

/// A candidate of the direct search and why it is implausible (empty: plausible).
struct DirectCandidate {
  ImageEllipse ellipse;
  double score = 0.0;
  double range_m = 0.0;
  std::string rejection;
};

/// Range of a mouth ellipse from the known diameter: the major axis is the unforeshortened
/// diameter.
double rangeFromDiameter(const CameraModel& cam, const Scene& scene, const ImageEllipse& e) {
  const Eigen::Vector3d ray = unproject(cam, e.center);
  const double f = std::sqrt(cam.fx * cam.fy);
  return f * scene.hole_diameter_m / e.major_px * ray.norm();
}

/// Plausibility of a mouth ellipse without a box pose; empty if plausible.
std::string implausibility(const CameraModel& cam, const Scene& scene, const ImageEllipse& e,
                           const std::vector<std::array<Eigen::Vector2d, 4>>& quads,
                           const Eigen::Vector3d* expected_axis_C,
                           const HoleDetectorOptions& options, double* range_m) {
  if (onTag(e, quads)) return "the dark blob lies on a detected tag";
  const double range = rangeFromDiameter(cam, scene, e);
  *range_m = range;
  if (!std::isfinite(range) || range < options.min_range_m || range > options.max_range_m) {
    char buf[128];
    std::snprintf(buf, sizeof(buf),
                  "the range from the diameter, %.3f m, is outside [%.3f, %.3f] m", range,
                  options.min_range_m, options.max_range_m);
    return buf;
  }
  const Eigen::Vector3d ray = unproject(cam, e.center);
  if (expected_axis_C != nullptr && expected_axis_C->norm() > 0.0) {
    const Eigen::Vector3d view = -ray.normalized();
    const Eigen::Vector3d axis = expected_axis_C->normalized();
    if (axis.dot(view) <= 0.0) return "a mouth on the expected axis would face away";
    const double expected_tilt = std::acos(std::clamp(axis.dot(view), -1.0, 1.0));
    const double tilt = std::acos(std::clamp(e.minor_px / e.major_px, 0.0, 1.0));
    if (std::abs(tilt - expected_tilt) > options.max_tilt_error_rad) {
      char buf[128];
      std::snprintf(buf, sizeof(buf),
                    "the blob's foreshortening (tilt %.1f deg) does not match the expected axis "
                    "(%.1f deg)",
                    tilt * 180.0 / M_PI, expected_tilt * 180.0 / M_PI);
      return buf;
    }
  }
  return "";
}

}  // namespace

const char* toString(HoleMethod method) {
  switch (method) {
    case HoleMethod::kNone:
      return "none";
    case HoleMethod::kPredictedRoi:
      return "predicted_roi";
    case HoleMethod::kDirect:
      return "direct";
  }
  return "unknown";
}

const char* toString(HoleStatus status) {
  switch (status) {
    case HoleStatus::kFound:
      return "found";
    case HoleStatus::kOccluded:
      return "occluded";
    case HoleStatus::kNotFound:
      return "not_found";
    case HoleStatus::kRejectedInconsistent:
      return "rejected_inconsistent";
  }
  return "unknown";
}

HoleInWorld holeInWorld(const HoleDetection& hole, const Eigen::Isometry3d& T_W_C) {
  return {T_W_C * hole.center_C, T_W_C.linear() * hole.axis_C};
}

ImageEllipse predictHoleEllipse(const CameraModel& cam, const Scene& scene,
                                const Eigen::Isometry3d& T_C_O) {
  const Eigen::Isometry3d T_C_H = T_C_O * scene.T_O_H();
  std::vector<cv::Point2f> rim;
  const double r = 0.5 * scene.hole_diameter_m;
  for (int i = 0; i < 72; ++i) {
    const double t = 2.0 * M_PI * i / 72;
    Eigen::Vector2d uv;
    if (project(cam, T_C_H * Eigen::Vector3d(r * std::cos(t), r * std::sin(t), 0.0), &uv)) {
      rim.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
    }
  }
  if (rim.size() < 6) return {};
  return fromRotatedRect(cv::fitEllipse(rim));
}

HoleDetection detectHole(const CameraModel& cam, const Scene& scene, const GrayImageView& image,
                         const BoxPose* box, const Eigen::Vector3d* expected_axis_C,
                         const HoleDetectorOptions& options) {
  HoleDetection out;
  if (image.data == nullptr || image.width < 8 || image.height < 8) {
    setStatus(&out, HoleStatus::kNotFound, "no image");
    return out;
  }
  // With a box pose only its prediction counts: never the whole-image search.
  if (box != nullptr && box->ok()) return detectAtPrediction(cam, scene, image, *box, options);

  const cv::Mat full(image.height, image.width, CV_8U, const_cast<std::uint8_t*>(image.data),
                     static_cast<std::size_t>(image.stride));
  std::vector<std::array<Eigen::Vector2d, 4>> quads = options.tag_quads;
  if (box != nullptr)
    quads.insert(quads.end(), box->detected_quads.begin(), box->detected_quads.end());

  // Direct search over the whole image.
  std::vector<DirectCandidate> candidates;
  for (auto& [e, fill] : darkEllipses(full, options.min_area_px)) {
    if (e.minor_px < 4.0) continue;
    // Prefer the darkest, most elliptical blob with a bright surround.
    const double inside = sampleBilinear(image, e.center.x(), e.center.y());
    double ring = 0.0;
    int n = 0;
    for (int i = 0; i < 16; ++i) {
      const Eigen::Vector2d p = ellipsePoint(e, 2.0 * M_PI * i / 16, 1.5);
      const double v = sampleBilinear(image, p.x(), p.y());
      if (v >= 0.0) {
        ring += v;
        ++n;
      }
    }
    if (n < 8 || inside < 0.0) continue;
    ring /= n;
    if (ring - inside < 40.0) continue;
    DirectCandidate c;
    c.ellipse = e;
    c.score = std::abs(fill - 1.0) - 0.002 * (ring - inside);
    c.rejection = implausibility(cam, scene, e, quads, expected_axis_C, options, &c.range_m);
    candidates.push_back(c);
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const DirectCandidate& a, const DirectCandidate& b) { return a.score < b.score; });
  // The best candidate that fails a check, reported when none passes.
  std::optional<DirectCandidate> rejected;
  const auto reject = [&](const DirectCandidate& c, const ImageEllipse& e, std::string why) {
    if (rejected) return;
    rejected = c;
    rejected->ellipse = e;
    rejected->rejection = std::move(why);
  };
  int tried = 0;
  for (const DirectCandidate& c : candidates) {
    if (!c.rejection.empty()) {
      reject(c, c.ellipse, c.rejection);
      continue;
    }
    if (++tried > 5) break;
    ImageEllipse refined;
    double rms = 0.0, inliers = 0.0;
    if (!refineEdges(image, c.ellipse, options.edge_rays, &refined, &rms, &inliers)) continue;
    // The mouth is an ellipse: its edges fit one (a dark polygon's do not).
    if (inliers < options.min_inlier_fraction || rms > options.max_edge_rms_px) {
      reject(c, refined,
             "the blob's edges do not fit an ellipse (" + percent(inliers) + " within 1 px, rms " +
                 pixels(rms) + ")");
      continue;
    }
    // The refined ellipse must still be plausible.
    double range = 0.0;
    const std::string why =
        implausibility(cam, scene, refined, quads, expected_axis_C, options, &range);
    if (!why.empty()) {
      reject(c, refined, why);
      continue;
    }
    out.method = HoleMethod::kDirect;
    out.ellipse = refined;
    out.edge_rms_px = rms;
    const Eigen::Vector3d ray = unproject(cam, refined.center);
    out.center_C = ray.normalized() * range;
    out.range_m = range;
    // Tilt from the axis ratio; the normal lies in the plane of the ray and the minor axis.
    const double tilt = std::acos(std::clamp(refined.minor_px / refined.major_px, 0.0, 1.0));
    const Eigen::Vector3d view = -ray.normalized();
    const Eigen::Vector3d minor_dir(-std::sin(refined.angle_rad), std::cos(refined.angle_rad), 0.0);
    const Eigen::Vector3d side = (minor_dir - minor_dir.dot(view) * view).normalized();
    const Eigen::Vector3d a = std::cos(tilt) * view + std::sin(tilt) * side;
    const Eigen::Vector3d b = std::cos(tilt) * view - std::sin(tilt) * side;
    if (expected_axis_C != nullptr) {
      out.axis_C = a.dot(*expected_axis_C) >= b.dot(*expected_axis_C) ? a : b;
    } else {
      out.axis_C = a;
      out.axis_ambiguous = tilt > 1e-3;
    }
    setStatus(&out, HoleStatus::kFound, "");
    return out;
  }
  if (rejected) {
    out.method = HoleMethod::kDirect;
    out.ellipse = rejected->ellipse;
    out.range_m = rejected->range_m;
    setStatus(&out, HoleStatus::kRejectedInconsistent, rejected->rejection);
    return out;
  }
  setStatus(&out, HoleStatus::kNotFound, "no dark ellipse with a bright surround");
  return out;
}

}  // namespace samfov
