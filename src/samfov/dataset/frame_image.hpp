#pragma once
/// @file
/// Decoding a dataset frame's image without throwing: a missing, empty, truncated or
/// undecodable file is a named reason (dataset_reader.hpp's IssueReason), so that one bad frame
/// never stops an evaluation.

#include <string>

#include "samfov/dataset/dataset_reader.hpp"
#include "samfov/perception/image_io.hpp"

namespace samfov::dataset {

struct FrameImage {
  bool ok = false;
  GrayImage image;                                     // 8-bit grey when ok
  IssueReason reason = IssueReason::kUnreadableImage;  // when not ok
  std::string detail;                                  // when not ok: one line naming the file
};

/// Loads `frame.path` as 8-bit grey (perception's loadGrayImage). Never throws for a bad file:
/// kMissingImage (not there), kEmptyImage (0 bytes), kTruncatedImage (a PNG without IEND, a
/// JPEG without EOI) or kUnreadableImage (cannot be opened or decoded).
FrameImage loadFrameImage(const Frame& frame);

/// The issue a failed load becomes (skipped) in a DatasetIssue list.
DatasetIssue issueOf(const Frame& frame, const FrameImage& image);

}  // namespace samfov::dataset
