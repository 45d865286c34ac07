// Corner accuracy on tag images that samfov's renderer did not draw (independent_tag_images.hpp:
// exact homographies, S x S supersampling, optional blur, noise of 2 grey levels, 40-55 px tags
// at 0.6-2 m and up to 60 deg of tilt), against the homography's corners: libapriltag's corners
// and the sub-pixel refinement's (tag_corner_refinement.hpp).
#include <gtest/gtest.h>

#include "independent_tag_images.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/tag_corner_refinement.hpp"

namespace samfov {
namespace {

namespace ind = test::independent;

struct Stats {
  int n = 0;
  double sum2 = 0.0, worst = 0.0;
  void add(double e) {
    ++n;
    sum2 += e * e;
    worst = std::max(worst, e);
  }
  double rms() const { return n > 0 ? std::sqrt(sum2 / n) : 0.0; }
};

struct Case {
  std::string name;
  int supersample;
  double blur_sigma;
};

struct CaseResult {
  int images = 0, detected = 0, refined = 0;
  Stats raw, refined_corners, from_truth;
  // Refined corners with an edge within 1 deg of the pixel grid or its diagonals, and the others.
  Stats grid_aligned, other;
  double refine_seconds = 0.0;
  int refine_calls = 0;
};

/// Error of a corner against the nearest true corner (the detection's det->p order is not the
/// generator's; the nearest is unambiguous at 40+ px).
double cornerError(const Eigen::Vector2d& c, const std::array<Eigen::Vector2d, 4>& truth) {
  double best = 1e9;
  for (const Eigen::Vector2d& t : truth) best = std::min(best, (c - t).norm());
  return best;
}

/// Angle (deg) from the direction of `d` to the nearest multiple of 45 deg.
double offGridDeg(const Eigen::Vector2d& d) {
  const double a = std::fmod(std::abs(std::atan2(d.y(), d.x()) * 180.0 / M_PI), 45.0);
  return std::min(a, 45.0 - a);
}

CaseResult measure(const Case& c, int n_images, unsigned seed0) {
  CaseResult out;
  AprilTagParams raw_params;  // samfov's defaults: decimate 2, refine_edges on
  raw_params.refine_corners = false;
  AprilTagParams refined_params = raw_params;
  refined_params.refine_corners = true;
  AprilTagDetector raw_detector(raw_params), refined_detector(refined_params);
  for (int i = 0; i < n_images; ++i) {
    ind::ImageSpec spec;
    spec.id = (7 * i) % 587;
    spec.supersample = c.supersample;
    spec.blur_sigma = c.blur_sigma;
    spec.seed = seed0 + static_cast<unsigned>(i);
    const ind::TagImage image = ind::makeTagImage(spec);
    ++out.images;
    for (const TagDetection& d : raw_detector.detect(image.view())) {
      if (d.id != image.id) continue;
      ++out.detected;
      for (int k = 0; k < 4; ++k) out.raw.add(cornerError(d.corners[k], image.corners));
    }
    for (const TagDetection& d : refined_detector.detect(image.view())) {
      if (d.id != image.id) continue;
      out.refined += d.corners_refined;
      for (int k = 0; k < 4; ++k) {
        const double e = cornerError(d.corners[k], image.corners);
        out.refined_corners.add(e);
        // The true corner it matched, and its two edges.
        int t = 0;
        for (int j = 1; j < 4; ++j) {
          if ((d.corners[k] - image.corners[j]).norm() < (d.corners[k] - image.corners[t]).norm())
            t = j;
        }
        const bool aligned =
            std::min(offGridDeg(image.corners[(t + 1) % 4] - image.corners[t]),
                     offGridDeg(image.corners[(t + 3) % 4] - image.corners[t])) < 1.0;
        (aligned ? out.grid_aligned : out.other).add(e);
      }
    }
    // The refinement's fixed point: started from the true corners, where does it go?
    std::array<Eigen::Vector2d, 4> start = image.corners;
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = refineQuadCorners(image.view(), &start).ok;
    out.refine_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++out.refine_calls;
    if (ok) {
      for (int k = 0; k < 4; ++k) out.from_truth.add(cornerError(start[k], image.corners));
    }
  }
  std::printf(
      "[independent] %-16s %d/%d detected, %d refined | libapriltag rms %.4f worst %.4f | "
      "refined rms %.4f worst %.4f | refined from the true corners rms %.4f worst %.4f px\n",
      c.name.c_str(), out.detected, out.images, out.refined, out.raw.rms(), out.raw.worst,
      out.refined_corners.rms(), out.refined_corners.worst, out.from_truth.rms(),
      out.from_truth.worst);
  std::printf(
      "[independent] %-16s refined, corners with an edge within 1 deg of a multiple of 45 deg: "
      "%d, rms %.4f worst %.4f; the others: %d, rms %.4f worst %.4f px; refinement %.2f ms per "
      "tag\n",
      c.name.c_str(), out.grid_aligned.n, out.grid_aligned.rms(), out.grid_aligned.worst,
      out.other.n, out.other.rms(), out.other.worst,
      1e3 * out.refine_seconds / std::max(1, out.refine_calls));
  return out;
}

TEST(IndependentTagCorners, RefinedCornersBeatLibapriltag) {
  // Bounds a few times the measured figures (rms / worst px, refined; libapriltag in brackets):
  // S8 no blur 0.014 / 0.041 (0.090 / 0.24), S8 blur 0.7 px 0.026 / 0.087 (0.061 / 0.18),
  // S4 blur 1.2 px 0.046 / 0.14 (0.083 / 0.28). S2 no blur 0.061 / 0.26 (0.12 / 0.46): there the
  // image itself cannot place grid-aligned edges (TwoByTwoSupersamplingHidesSubPixelShifts).
  struct Expect {
    Case c;
    double rms, worst;
  };
  const std::vector<Expect> expects = {{{"S8, no blur", 8, 0.0}, 0.035, 0.10},
                                       {{"S8, blur 0.7 px", 8, 0.7}, 0.06, 0.20},
                                       {{"S4, blur 1.2 px", 4, 1.2}, 0.10, 0.30},
                                       {{"S2, no blur", 2, 0.0}, 0.12, 0.45}};
  for (std::size_t ci = 0; ci < expects.size(); ++ci) {
    const Expect& x = expects[ci];
    const CaseResult r = measure(x.c, 40, 1000u * static_cast<unsigned>(ci + 1));
    EXPECT_GE(r.detected, 38) << x.c.name;
    EXPECT_GE(r.refined, r.detected - 2) << x.c.name;  // bits under 2.5 px are left as they are
    EXPECT_LT(r.refined_corners.rms(), x.rms) << x.c.name;
    EXPECT_LT(r.refined_corners.worst, x.worst) << x.c.name;
    // Clearly better than libapriltag's own corners.
    EXPECT_LT(r.refined_corners.rms(), 0.7 * r.raw.rms()) << x.c.name;
    EXPECT_LT(r.refined_corners.worst, r.raw.worst) << x.c.name;
    // Converged: from libapriltag's corners as from the true ones.
    EXPECT_NEAR(r.refined_corners.rms(), r.from_truth.rms(), 0.01) << x.c.name;
  }
}

TEST(IndependentTagCorners, TwoByTwoSupersamplingHidesSubPixelShifts) {
  // A tag square to the pixel grid, once with its edges at x = c + 0.30 and once at c + 0.70:
  // the 2 x 2 point samples of each pixel sit at c + 0.25 and c + 0.75, so no sample changes
  // side and the two images (noise-free) are identical, though every corner moved 0.4 px. Any
  // estimate is then off by up to 0.2 px in x on one of them, 0.25 px per edge in general and
  // 0.35 px at a corner of two such edges. With 8 x 8 samples the images differ.
  for (const int S : {2, 8}) {
    ind::ImageSpec spec;
    spec.id = 5;
    spec.supersample = S;
    spec.noise_sigma = 0.0;
    ind::TagPose pose;
    pose.side_px = 48.0;  // edges and bit boundaries at u + 6k
    pose.v = 240.0;
    std::mt19937 rng_a(7), rng_b(7);
    pose.u = 320.30;
    const ind::TagImage a = ind::renderTagImage(spec, pose, rng_a);
    pose.u = 320.70;
    const ind::TagImage b = ind::renderTagImage(spec, pose, rng_b);
    EXPECT_NEAR((a.corners[0] - b.corners[0]).norm(), 0.4, 1e-9);
    int differing = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) differing += a.pixels[i] != b.pixels[i];
    std::printf("[independent] S%d: tag moved 0.4 px, %d pixels differ\n", S, differing);
    if (S == 2) {
      EXPECT_EQ(differing, 0);
    } else {
      EXPECT_GT(differing, 100);
    }
  }
}

}  // namespace
}  // namespace samfov
