#include "samfov/perception/tag_corner_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "samfov/perception/camera_model.hpp"

namespace samfov {
namespace {

/// Bilinear grey value at (x, y) in OpenCV's convention (pixel (i, j) is centred on (i, j));
/// false outside the image.
bool sampleBilinear(const GrayImageView& image, double x, double y, double* value) {
  if (!(x >= 0.0 && y >= 0.0 && x <= image.width - 1.0 && y <= image.height - 1.0)) return false;
  const int x0 = std::min(static_cast<int>(x), image.width - 2);
  const int y0 = std::min(static_cast<int>(y), image.height - 2);
  const double ax = x - x0, ay = y - y0;
  const std::uint8_t* row0 = image.data + static_cast<std::ptrdiff_t>(y0) * image.stride + x0;
  const std::uint8_t* row1 = row0 + image.stride;
  const double top = (1.0 - ax) * row0[0] + ax * row0[1];
  const double bottom = (1.0 - ax) * row1[0] + ax * row1[1];
  *value = (1.0 - ay) * top + ay * bottom;
  return true;
}

/// A line n . p = c with |n| = 1.
struct Line {
  Eigen::Vector2d n = Eigen::Vector2d::UnitX();
  double c = 0.0;
};

/// Total least squares line through weighted points; false if degenerate.
bool fitLine(const std::vector<Eigen::Vector2d>& points, const std::vector<double>& weights,
             Line* line) {
  double w_sum = 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    w_sum += weights[i];
    mean += weights[i] * points[i];
  }
  if (!(w_sum > 0.0)) return false;
  mean /= w_sum;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d d = points[i] - mean;
    scatter += weights[i] * d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()(1) > 0.0)) return false;
  // Points spread along the line: the spread across must be far smaller.
  if (eig.eigenvalues()(0) > 0.01 * eig.eigenvalues()(1)) return false;
  line->n = eig.eigenvectors().col(0).normalized();
  line->c = line->n.dot(mean);
  return true;
}

/// Huber-reweighted total least squares (3 rounds); returns the residual RMS of the inliers.
bool fitLineRobust(const std::vector<Eigen::Vector2d>& points, Line* line, double* rms) {
  std::vector<double> weights(points.size(), 1.0);
  if (!fitLine(points, weights, line)) return false;
  std::vector<double> abs_residual(points.size());
  for (int round = 0; round < 3; ++round) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      abs_residual[i] = std::abs(line->n.dot(points[i]) - line->c);
    }
    std::vector<double> sorted = abs_residual;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double sigma = std::max(0.02, 1.4826 * sorted[sorted.size() / 2]);
    const double k = 1.345 * sigma;
    for (std::size_t i = 0; i < points.size(); ++i) {
      weights[i] = abs_residual[i] <= k ? 1.0 : k / abs_residual[i];
      if (abs_residual[i] > 6.0 * sigma) weights[i] = 0.0;
    }
    if (!fitLine(points, weights, line)) return false;
  }
  double sum2 = 0.0, w_sum = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double r = line->n.dot(points[i]) - line->c;
    sum2 += weights[i] * r * r;
    w_sum += weights[i];
  }
  *rms = std::sqrt(sum2 / std::max(w_sum, 1e-12));
  return true;
}

bool intersect(const Line& a, const Line& b, Eigen::Vector2d* p) {
  Eigen::Matrix2d A;
  A.row(0) = a.n.transpose();
  A.row(1) = b.n.transpose();
  const double det = A.determinant();
  // Adjacent quad edges are far from parallel (a tag seen at less than ~85 deg of obliquity).
  if (std::abs(det) < 0.05) return false;
  *p = A.inverse() * Eigen::Vector2d(a.c, b.c);
  return true;
}

}  // namespace

CornerRefinementResult refineQuadCorners(const GrayImageView& image,
                                         std::array<Eigen::Vector2d, 4>* corners,
                                         const CornerRefinementOptions& options,
                                         const LensUndistortion* lens) {
  CornerRefinementResult result;
  if (corners == nullptr || image.data == nullptr || image.width < 2 || image.height < 2) {
    return result;
  }
  const bool mapped = lens != nullptr && lens->undistort && lens->distort;
  auto toFit = [&](const Eigen::Vector2d& p) { return mapped ? lens->undistort(p) : p; };
  auto toImage = [&](const Eigen::Vector2d& q) { return mapped ? lens->distort(q) : q; };

  const std::array<Eigen::Vector2d, 4> input = *corners;
  std::array<Eigen::Vector2d, 4> fit_corners;  // current corners in the fitting space
  for (int k = 0; k < 4; ++k) fit_corners[k] = toFit(input[k]);

  const double h = options.sample_step_px;
  std::vector<double> profile;
  std::vector<Eigen::Vector2d> points;
  for (int iteration = 0; iteration < std::max(1, options.iterations); ++iteration) {
    std::array<Line, 4> lines;
    int edge_points = 0;
    for (int e = 0; e < 4; ++e) {
      const Eigen::Vector2d q0 = fit_corners[e], q1 = fit_corners[(e + 1) % 4];
      const Eigen::Vector2d p0 = toImage(q0), p1 = toImage(q1);
      const double length = (p1 - p0).norm();
      if (!(length > 4.0)) return result;
      // Tag bit thickness across this edge: the quad's extent along the edge normal (to the
      // opposite edge's midpoint) over the border's bit count. Foreshortening makes it smaller
      // than the edge length suggests; the profile must stay inside the border bit.
      const Eigen::Vector2d edge_normal = Eigen::Vector2d(-(p1 - p0).y(), (p1 - p0).x()) / length;
      const Eigen::Vector2d opposite_mid =
          0.5 * (toImage(fit_corners[(e + 2) % 4]) + toImage(fit_corners[(e + 3) % 4]));
      const double bit =
          std::abs(edge_normal.dot(opposite_mid - p0)) / std::max(1, options.border_bits);
      if (!(bit >= options.min_bit_px)) return result;
      const double R = std::clamp(0.45 * bit, options.min_half_width_px, options.max_half_width_px);
      // Keep the profiles clear of the neighbouring edges' blur near the corners.
      const double margin = R + 2.0;
      if (length <= 2.0 * margin + 2.0) return result;
      const int n_steps = static_cast<int>(std::floor(R / h));
      const int n_profiles =
          static_cast<int>(std::floor((length - 2.0 * margin) / options.edge_spacing_px)) + 1;
      points.clear();
      for (int i = 0; i < n_profiles; ++i) {
        const double t = (margin + i * options.edge_spacing_px) / length;
        const Eigen::Vector2d q = q0 + t * (q1 - q0);
        const Eigen::Vector2d p = toImage(q);
        // Local edge direction in the image (the mapped line bends with the distortion).
        const double dt = std::min(0.5 / length, 0.01);
        Eigen::Vector2d tangent =
            toImage(q0 + (t + dt) * (q1 - q0)) - toImage(q0 + (t - dt) * (q1 - q0));
        if (!(tangent.norm() > 0.0)) continue;
        tangent.normalize();
        const Eigen::Vector2d normal(-tangent.y(), tangent.x());
        profile.resize(2 * n_steps + 1);
        bool inside = true;
        for (int j = -n_steps; j <= n_steps && inside; ++j) {
          const Eigen::Vector2d s = p + (j * h) * normal;
          inside = sampleBilinear(image, s.x(), s.y(), &profile[j + n_steps]);
        }
        if (!inside) continue;
        const double contrast = profile.back() - profile.front();
        if (std::abs(contrast) < options.min_contrast) continue;
        const double sign = contrast > 0.0 ? 1.0 : -1.0;
        // Centroid of the gradient (its positive part in the step's direction).
        double w_sum = 0.0, ws_sum = 0.0;
        for (int j = 0; j < 2 * n_steps; ++j) {
          const double w = std::max(0.0, sign * (profile[j + 1] - profile[j]));
          w_sum += w;
          ws_sum += w * ((j - n_steps) * h + 0.5 * h);
        }
        if (!(w_sum > 0.0)) continue;
        const double offset = ws_sum / w_sum;
        points.push_back(toFit(p + offset * normal));
      }
      if (points.size() < 6) return result;
      double rms = 0.0;
      if (!fitLineRobust(points, &lines[e], &rms)) return result;
      result.edge_rms_px[e] = rms;
      edge_points += static_cast<int>(points.size());
    }
    std::array<Eigen::Vector2d, 4> next;
    for (int k = 0; k < 4; ++k) {
      // Corner k joins edge k-1 (from corner k-1) and edge k (to corner k+1).
      if (!intersect(lines[(k + 3) % 4], lines[k], &next[k])) return result;
    }
    fit_corners = next;
    result.edge_points = edge_points;
  }
  std::array<Eigen::Vector2d, 4> refined;
  for (int k = 0; k < 4; ++k) {
    refined[k] = toImage(fit_corners[k]);
    if (!((refined[k] - input[k]).norm() <= options.max_corner_shift_px)) return result;
  }
  *corners = refined;
  result.ok = true;
  return result;
}

Eigen::Matrix3d homographyFromTagCorners(const std::array<Eigen::Vector2d, 4>& corners) {
  static const std::array<Eigen::Vector2d, 4> kTag = {Eigen::Vector2d(-1, 1), Eigen::Vector2d(1, 1),
                                                      Eigen::Vector2d(1, -1),
                                                      Eigen::Vector2d(-1, -1)};
  // h = (h00 h01 h02 h10 h11 h12 h20 h21), h22 = 1.
  Eigen::Matrix<double, 8, 8> A = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 1> b;
  for (int k = 0; k < 4; ++k) {
    const double x = kTag[k].x(), y = kTag[k].y();
    const double u = corners[k].x(), v = corners[k].y();
    A.row(2 * k) << x, y, 1, 0, 0, 0, -u * x, -u * y;
    A.row(2 * k + 1) << 0, 0, 0, x, y, 1, -v * x, -v * y;
    b(2 * k) = u;
    b(2 * k + 1) = v;
  }
  const Eigen::Matrix<double, 8, 1> h = A.fullPivLu().solve(b);
  Eigen::Matrix3d H;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  return H;
}

LensUndistortion lensUndistortionOf(const CameraModel& cam) {
  LensUndistortion lens;
  if (!cam.hasDistortion()) return lens;
  lens.undistort = [cam](const Eigen::Vector2d& uv) { return undistortPixel(cam, uv); };
  lens.distort = [cam](const Eigen::Vector2d& uv) {
    const Eigen::Vector2d xy((uv.x() - cam.cx) / cam.fx, (uv.y() - cam.cy) / cam.fy);
    const Eigen::Vector2d xy_d = distortNormalized(cam, xy);
    return Eigen::Vector2d(cam.fx * xy_d.x() + cam.cx, cam.fy * xy_d.y() + cam.cy);
  };
  return lens;
}

}  // namespace samfov
