#include "samfov/dataset/frame_image.hpp"

#include <filesystem>
#include <system_error>

#include "samfov/core/error.hpp"

namespace samfov::dataset {

FrameImage loadFrameImage(const Frame& frame) {
  namespace fs = std::filesystem;
  FrameImage out;
  std::error_code ec;
  if (!fs::is_regular_file(frame.path, ec)) {
    out.reason = IssueReason::kMissingImage;
    out.detail = frame.path + ": no such image file";
    return out;
  }
  if (fs::file_size(frame.path, ec) == 0 && !ec) {
    out.reason = IssueReason::kEmptyImage;
    out.detail = frame.path + ": empty image file (0 bytes)";
    return out;
  }
  try {
    out.image = loadGrayImage(frame.path);
    out.ok = true;
  } catch (const Error& e) {
    // loadGrayImage names a truncated PNG/JPEG as such; anything else did not decode.
    const std::string message = e.what();
    out.reason = message.find("truncated") != std::string::npos ? IssueReason::kTruncatedImage
                                                                : IssueReason::kUnreadableImage;
    out.detail = message;
  } catch (const std::exception& e) {
    out.reason = IssueReason::kUnreadableImage;
    out.detail = frame.path + ": " + e.what();
  }
  return out;
}

DatasetIssue issueOf(const Frame& frame, const FrameImage& image) {
  return {image.reason, frame.path, 0, image.detail, true};
}

}  // namespace samfov::dataset
