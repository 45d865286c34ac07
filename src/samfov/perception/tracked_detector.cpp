#include "samfov/perception/tracked_detector.hpp"

#include <algorithm>
#include <cmath>

namespace samfov {

TrackedTagDetector::TrackedTagDetector(const AprilTagParams& params,
                                       const TrackedDetectorOptions& options)
    : detector_(params), options_(options) {}

void TrackedTagDetector::reset() {
  last_.clear();
  previous_.clear();
  frames_since_full_ = 0;
}

std::vector<TrackedTagDetector::Rect> TrackedTagDetector::predictRois(int width, int height) const {
  std::vector<Rect> rois;
  for (const TagDetection& d : last_) {
    // Constant-velocity prediction of the corners from the previous frame, when the tag was there.
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
    for (const TagDetection& p : previous_) {
      if (p.id == d.id && (p.center - d.center).norm() < 100.0) velocity = d.center - p.center;
    }
    double umin = 1e18, umax = -1e18, vmin = 1e18, vmax = -1e18;
    for (const auto& c : d.corners) {
      const Eigen::Vector2d q = c + velocity;
      umin = std::min({umin, q.x(), c.x()});
      umax = std::max({umax, q.x(), c.x()});
      vmin = std::min({vmin, q.y(), c.y()});
      vmax = std::max({vmax, q.y(), c.y()});
    }
    const double margin =
        options_.margin_px + options_.margin_fraction * std::max(umax - umin, vmax - vmin);
    Rect r{static_cast<int>(std::floor(umin - margin)), static_cast<int>(std::floor(vmin - margin)),
           static_cast<int>(std::ceil(umax + margin)) + 1,
           static_cast<int>(std::ceil(vmax + margin)) + 1};
    r.x0 = std::max(0, r.x0);
    r.y0 = std::max(0, r.y0);
    r.x1 = std::min(width, r.x1);
    r.y1 = std::min(height, r.y1);
    if (r.x1 > r.x0 && r.y1 > r.y0) rois.push_back(r);
  }
  // Merge overlapping rectangles so that no tag is detected twice.
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < rois.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < rois.size() && !merged; ++j) {
        const Rect& a = rois[i];
        const Rect& b = rois[j];
        if (a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1) {
          rois[i] = Rect{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
                         std::max(a.y1, b.y1)};
          rois.erase(rois.begin() + static_cast<std::ptrdiff_t>(j));
          merged = true;
        }
      }
    }
  }
  return rois;
}

std::vector<TagDetection> TrackedTagDetector::detect(const GrayImageView& image) {
  stats_ = TrackedDetectionStats{};
  std::vector<TagDetection> result;
  const bool periodic =
      options_.full_frame_interval > 0 && frames_since_full_ >= options_.full_frame_interval;
  bool run_full = last_.empty() || periodic;
  if (!run_full) {
    const std::vector<Rect> rois = predictRois(image.width, image.height);
    double area = 0.0;
    for (const Rect& r : rois) area += static_cast<double>(r.x1 - r.x0) * (r.y1 - r.y0);
    stats_.num_rois = static_cast<int>(rois.size());
    stats_.roi_area_fraction = area / (static_cast<double>(image.width) * image.height);
    if (rois.empty() || stats_.roi_area_fraction > options_.max_roi_area_fraction) {
      run_full = true;
    } else {
      for (const Rect& r : rois) {
        auto found = detector_.detectInRegion(image, r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0);
        result.insert(result.end(), found.begin(), found.end());
      }
      // Every tracked tag must be found again; otherwise fall back to the full frame.
      for (const TagDetection& d : last_) {
        const bool again = std::any_of(result.begin(), result.end(), [&](const TagDetection& r) {
          return r.id == d.id && (r.center - d.center).norm() < 150.0;
        });
        if (!again) {
          run_full = true;
          stats_.fallback = true;
          break;
        }
      }
    }
  }
  if (run_full) {
    result = detector_.detect(image);
    stats_.full_frame = true;
    frames_since_full_ = 0;
  } else {
    std::sort(result.begin(), result.end(), [](const TagDetection& a, const TagDetection& b) {
      if (a.id != b.id) return a.id < b.id;
      return a.corners[0].x() < b.corners[0].x() ||
             (a.corners[0].x() == b.corners[0].x() && a.corners[0].y() < b.corners[0].y());
    });
    ++frames_since_full_;
  }
  previous_ = last_;
  last_ = result;
  return result;
}

}  // namespace samfov
