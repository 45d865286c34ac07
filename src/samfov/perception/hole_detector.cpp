#include "samfov/perception/hole_detector.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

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
                 ImageEllipse* refined, double* rms) {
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
  if (image.data == nullptr || image.width < 8 || image.height < 8) return out;
  const cv::Mat full(image.height, image.width, CV_8U, const_cast<std::uint8_t*>(image.data),
                     static_cast<std::size_t>(image.stride));

  if (box != nullptr && box->ok()) {
    const Eigen::Isometry3d T_C_H = box->T_C_O * scene.T_O_H();
    Eigen::Vector2d centre_uv;
    const Eigen::Vector3d axis_C = T_C_H.linear().col(2);
    // The mouth must face the camera to be seen.
    if (axis_C.dot(T_C_H.translation()) < 0.0 && project(cam, T_C_H.translation(), &centre_uv)) {
      out.predicted = predictHoleEllipse(cam, scene, box->T_C_O);
      const double half = 0.5 * out.predicted.major_px *
                              (1.0 + 2.0 * scene.hole_rim_width_m / scene.hole_diameter_m) +
                          options.roi_margin_px;
      const int x0 = std::max(0, static_cast<int>(out.predicted.center.x() - half));
      const int y0 = std::max(0, static_cast<int>(out.predicted.center.y() - half));
      const int x1 = std::min(image.width, static_cast<int>(out.predicted.center.x() + half) + 1);
      const int y1 = std::min(image.height, static_cast<int>(out.predicted.center.y() + half) + 1);
      if (x1 - x0 >= 8 && y1 - y0 >= 8 && out.predicted.major_px >= 4.0) {
        const cv::Mat roi = full(cv::Rect(x0, y0, x1 - x0, y1 - y0));
        double best_score = 1e9;
        ImageEllipse best;
        for (auto& [e, fill] :
             darkEllipses(roi, 0.1 * out.predicted.major_px * out.predicted.minor_px)) {
          ImageEllipse candidate = e;
          candidate.center += Eigen::Vector2d(x0, y0);
          const double offset =
              (candidate.center - out.predicted.center).norm() / out.predicted.major_px;
          const double size = std::abs(std::log(candidate.major_px / out.predicted.major_px));
          if (offset > options.max_center_offset || size > 0.5) continue;
          const double score = offset + size + std::abs(fill - 1.0);
          if (score < best_score) {
            best_score = score;
            best = candidate;
          }
        }
        if (best_score < 1e9) {
          ImageEllipse refined;
          double rms = 0.0;
          if (refineEdges(image, best, options.edge_rays, &refined, &rms)) {
            out.found = true;
            out.method = HoleMethod::kPredictedRoi;
            out.ellipse = refined;
            out.edge_rms_px = rms;
            // A circle's projected centre is not its ellipse's centre; carry the model's offset
            // over, then intersect the ray with the top face.
            const Eigen::Vector2d bias = out.predicted.center - centre_uv;
            const Eigen::Vector3d ray = unproject(cam, refined.center - bias);
            out.center_C = intersectRayPlane(ray, T_C_H.translation(), axis_C);
            out.axis_C = axis_C;
            return out;
          }
        }
      }
    }
  }

  // Direct search over the whole image.
  double best_score = 1e9;
  ImageEllipse best;
  for (auto& [e, fill] : darkEllipses(full, options.min_area_px)) {
    if (e.minor_px < 4.0) continue;
    // Prefer the darkest, most elliptical blob with a bright surround.
    const double inside = sampleBilinear(image, e.center.x(), e.center.y());
    double ring = 0.0;
    int n = 0;
    for (int i = 0; i < 16; ++i) {
      const double t = 2.0 * M_PI * i / 16;
      const double c = std::cos(e.angle_rad), s = std::sin(e.angle_rad);
      const Eigen::Vector2d local(0.75 * e.major_px * std::cos(t), 0.75 * e.minor_px * std::sin(t));
      const double v = sampleBilinear(image, e.center.x() + c * local.x() - s * local.y(),
                                      e.center.y() + s * local.x() + c * local.y());
      if (v >= 0.0) {
        ring += v;
        ++n;
      }
    }
    if (n < 8 || inside < 0.0) continue;
    ring /= n;
    if (ring - inside < 40.0) continue;
    const double score = std::abs(fill - 1.0) - 0.002 * (ring - inside);
    if (score < best_score) {
      best_score = score;
      best = e;
    }
  }
  if (best_score >= 1e9) return out;
  ImageEllipse refined;
  double rms = 0.0;
  if (!refineEdges(image, best, options.edge_rays, &refined, &rms)) return out;
  out.found = true;
  out.method = HoleMethod::kDirect;
  out.ellipse = refined;
  out.edge_rms_px = rms;
  // Range from the known diameter: the major axis is the unforeshortened diameter.
  const Eigen::Vector3d ray = unproject(cam, refined.center);
  const double f = std::sqrt(cam.fx * cam.fy);
  const double range = f * scene.hole_diameter_m / refined.major_px * ray.norm();
  out.center_C = ray.normalized() * range;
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
  return out;
}

}  // namespace samfov
