#pragma once
/// @file
/// AprilTag detection in regions of interest predicted from the last frames' corners, with
/// full-frame detection as the fallback (first frame, a tracked tag lost, or every N frames to
/// pick up new tags). ROI origins are aligned to 4 x decimate (AprilTagDetector::detectInRegion),
/// so a tag's corners match full-frame detection.

#include <vector>

#include "samfov/perception/apriltag_detector.hpp"

namespace samfov {

struct TrackedDetectorOptions {
  double margin_px = 16.0;             // added around each predicted tag box
  double margin_fraction = 0.35;       // ... plus this fraction of the tag's box size
  int full_frame_interval = 0;         // also run full frame every N frames (0: only as fallback)
  double max_roi_area_fraction = 0.5;  // larger union of ROIs: run full frame instead
};

struct TrackedDetectionStats {
  bool full_frame = false;
  int num_rois = 0;
  double roi_area_fraction = 0.0;
  bool fallback = false;  // a tracked tag was missing from its ROI, full frame was run
};

class TrackedTagDetector {
 public:
  TrackedTagDetector(const AprilTagParams& params, const TrackedDetectorOptions& options = {});

  /// Detects tags in the next frame of a sequence.
  std::vector<TagDetection> detect(const GrayImageView& image);
  /// Forgets the track (the next frame is full frame).
  void reset();
  const TrackedDetectionStats& lastStats() const { return stats_; }
  AprilTagDetector& detector() { return detector_; }

 private:
  struct Rect {
    int x0, y0, x1, y1;
  };
  std::vector<Rect> predictRois(int width, int height) const;

  AprilTagDetector detector_;
  TrackedDetectorOptions options_;
  std::vector<TagDetection> last_;
  std::vector<TagDetection> previous_;
  int frames_since_full_ = 0;
  TrackedDetectionStats stats_;
};

}  // namespace samfov
