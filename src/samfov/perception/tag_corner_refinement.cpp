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

/// libapriltag's tag coordinates of det->p[0..3].
const std::array<Eigen::Vector2d, 4> kTagCorners = {
    Eigen::Vector2d(-1, 1), Eigen::Vector2d(1, 1), Eigen::Vector2d(1, -1), Eigen::Vector2d(-1, -1)};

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

double normalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

/// The edge's position along `normal` from `p` (px): the centroid of the profile's gradient over
/// a window of +-R centred on the edge itself. The window is re-centred on each new estimate until
/// it stops moving: a window centred on a symmetric blur of a step gives the step exactly, however
/// much of the blur it cuts off, while one centred elsewhere (on the current line, which is off
/// by the input's error) is pulled towards its own centre, the more so the wider the blur.
///
/// The tag's next edges run parallel to this one a bit away on both sides (the border bit's inner
/// edge against a white data bit, the white quiet zone's outer edge against the background), at
/// w_plus along +normal and w_minus along -normal. Their blur reaches into the window with the
/// opposite sign, unequally on the two sides, and pulls the centroid away from the nearer and
/// stronger one. Their part of the gradient is taken out first: each is modelled as a Gaussian
/// blur of a step between the levels at the bit centres on either side of it, with the blur
/// measured from this edge's own steepest slope. w_plus, w_minus <= 0: no neighbours modelled.
bool edgeOffset(const GrayImageView& image, const Eigen::Vector2d& p, const Eigen::Vector2d& normal,
                double R, double h, int n_steps, double min_contrast, double w_plus, double w_minus,
                std::vector<double>* profile, double* offset) {
  auto at = [&](double s, double* v) {
    const Eigen::Vector2d q = p + s * normal;
    return sampleBilinear(image, q.x(), q.y(), v);
  };
  const bool neighbours = w_plus > 0.0 && w_minus > 0.0;
  std::vector<double> diff(2 * n_steps);
  double centre = 0.0;
  for (int round = 0; round < 12; ++round) {
    profile->resize(2 * n_steps + 1);
    for (int j = -n_steps; j <= n_steps; ++j) {
      if (!at(centre + j * h, &(*profile)[j + n_steps])) return false;
    }
    const double contrast = profile->back() - profile->front();
    if (std::abs(contrast) < min_contrast) return false;
    const double sign = contrast > 0.0 ? 1.0 : -1.0;
    for (int j = 0; j < 2 * n_steps; ++j) diff[j] = (*profile)[j + 1] - (*profile)[j];
    if (neighbours) {
      double m_plus, m_minus, o_plus, o_minus;
      if (at(centre + 0.5 * w_plus, &m_plus) && at(centre - 0.5 * w_minus, &m_minus) &&
          at(centre + 1.5 * w_plus, &o_plus) && at(centre - 1.5 * w_minus, &o_minus)) {
        // The blur: a Gaussian's steepest slope is its step over sqrt(2 pi) sigma (slope over
        // 3 samples, against the noise).
        double slope = 0.0;
        for (int j = 1; j + 1 < 2 * n_steps; ++j) {
          slope = std::max(slope, sign * (diff[j - 1] + diff[j] + diff[j + 1]) / (3.0 * h));
        }
        const double step = std::abs(m_plus - m_minus);
        if (slope > 0.0 && step > min_contrast) {
          const double sigma =
              std::clamp(step / (std::sqrt(2.0 * M_PI) * slope), 0.3, 0.5 * R + 1.0);
          // Each neighbour's step, integrated over each sample interval (steps under the
          // contrast floor are left alone).
          auto remove = [&](double amplitude, double x) {
            if (!(std::abs(amplitude) >= min_contrast)) return;
            double cdf0 = normalCdf((centre - n_steps * h - x) / sigma);
            for (int j = 0; j < 2 * n_steps; ++j) {
              const double cdf1 = normalCdf((centre + (j + 1 - n_steps) * h - x) / sigma);
              diff[j] -= amplitude * (cdf1 - cdf0);
              cdf0 = cdf1;
            }
          };
          remove(o_plus - m_plus, centre + w_plus);
          remove(m_minus - o_minus, centre - w_minus);
        }
      }
    }
    // Centroid of the gradient (its positive part in the step's direction).
    double w_sum = 0.0, ws_sum = 0.0;
    for (int j = 0; j < 2 * n_steps; ++j) {
      const double w = std::max(0.0, sign * diff[j]);
      w_sum += w;
      ws_sum += w * ((j - n_steps) * h + 0.5 * h);
    }
    if (!(w_sum > 0.0)) return false;
    const double step = ws_sum / w_sum;
    centre += step;
    if (!(std::abs(centre) <= R)) return false;
    if (std::abs(step) < 1e-3) break;
  }
  *offset = centre;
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
    // The tag plane (quad = [-1, 1]^2, one bit = 2 / border_bits) to the fitting space.
    const Eigen::Matrix3d H = homographyFromTagCorners(fit_corners);
    const Eigen::Matrix3d H_inv = H.inverse();
    const double bit_tag = 2.0 / std::max(1, options.border_bits);
    for (int e = 0; e < 4; ++e) {
      const Eigen::Vector2d q0 = fit_corners[e], q1 = fit_corners[(e + 1) % 4];
      // Towards the tag's centre, in tag coordinates (the edge's midpoint is a unit axis).
      const Eigen::Vector2d inward = -0.5 * (kTagCorners[e] + kTagCorners[(e + 1) % 4]);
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
      const double R = std::clamp(0.35 * bit, options.min_half_width_px, options.max_half_width_px);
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
        // The neighbouring edges one tag bit inside and outside, along this normal.
        double w_plus = 0.0, w_minus = 0.0;
        {
          const Eigen::Vector3d g = H_inv * q.homogeneous();
          if (std::abs(g.z()) > 1e-12) {
            const Eigen::Vector2d tag = g.hnormalized();
            const Eigen::Vector2d in =
                toImage((H * (tag + bit_tag * inward).homogeneous()).hnormalized());
            const Eigen::Vector2d out =
                toImage((H * (tag - bit_tag * inward).homogeneous()).hnormalized());
            const double d_in = normal.dot(in - p), d_out = normal.dot(out - p);
            if (d_in * d_out < 0.0) {
              w_plus = std::max(d_in, d_out);
              w_minus = -std::min(d_in, d_out);
            }
          }
        }
        double offset = 0.0;
        if (!edgeOffset(image, p, normal, R, h, n_steps, options.min_contrast, w_plus, w_minus,
                        &profile, &offset)) {
          continue;
        }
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
