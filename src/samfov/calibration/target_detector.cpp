#include "samfov/calibration/target_detector.hpp"

#include <glob.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "samfov/core/error.hpp"

namespace samfov {
namespace {

cv::Mat wrap(const GrayImageView& image) {
  return cv::Mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data),
                 static_cast<std::size_t>(image.stride));
}

double meanInQuad(const cv::Mat& gray, const std::vector<cv::Point2f>& quad) {
  cv::Mat mask = cv::Mat::zeros(gray.size(), CV_8UC1);
  std::vector<cv::Point> poly;
  cv::Point2f centre(0.f, 0.f);
  for (const auto& p : quad) centre += p * 0.25f;
  // Shrink towards the centre so that the blurred edges do not count.
  for (const auto& p : quad) {
    const cv::Point2f q = centre + 0.5f * (p - centre);
    poly.emplace_back(cvRound(q.x), cvRound(q.y));
  }
  cv::fillConvexPoly(mask, poly, cv::Scalar(255));
  if (cv::countNonZero(mask) == 0) {
    const int x = std::clamp(cvRound(centre.x), 0, gray.cols - 1);
    const int y = std::clamp(cvRound(centre.y), 0, gray.rows - 1);
    return gray.at<std::uint8_t>(y, x);
  }
  return cv::mean(gray, mask)[0];
}

/// Smallest distance from each point to its neighbours, for an adaptive sub-pixel window.
int subpixelHalfWindow(const std::vector<cv::Point2f>& points, double spacing_fraction, int fixed) {
  if (fixed > 0) return fixed;
  double min_spacing = 1e9;
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = i + 1; j < points.size(); ++j)
      min_spacing = std::min(min_spacing, static_cast<double>(cv::norm(points[i] - points[j])));
  return std::clamp(static_cast<int>(spacing_fraction * min_spacing), 2, 11);
}

}  // namespace

struct TargetDetector::Impl {
  CalibrationTarget target;
  TargetDetectorOptions options;
  std::unique_ptr<AprilTagDetector> apriltag;

  std::optional<TargetObservation> detectChessboard(const cv::Mat& gray) const {
    const cv::Size pattern(target.cols, target.rows);
    std::vector<cv::Point2f> corners;
    const int flags =
        cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
    if (!cv::findChessboardCorners(gray, pattern, corners, flags)) return std::nullopt;
    if (options.subpixel) {
      // The window must not reach the next corner.
      const int half = subpixelHalfWindow(corners, options.subpixel_spacing_fraction,
                                          options.subpixel_half_window);
      cv::cornerSubPix(gray, corners, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
    }
    TargetObservation obs;
    obs.width = gray.cols;
    obs.height = gray.rows;
    // Square (1,1) between corners 0, 1, cols, cols+1 has the colour of the square outside
    // corner 0 (dark by convention); the last interior square has the other colour iff
    // rows + cols is odd.
    const int c = target.cols;
    const int n = static_cast<int>(corners.size());
    const double first = meanInQuad(gray, {corners[0], corners[1], corners[c + 1], corners[c]});
    const double last =
        meanInQuad(gray, {corners[n - 1], corners[n - 2], corners[n - c - 2], corners[n - c - 1]});
    if ((target.rows + target.cols) % 2 == 1) {
      if (first > last) std::reverse(corners.begin(), corners.end());
    } else {
      obs.orientation_ambiguous = true;
    }
    for (int i = 0; i < n; ++i) {
      obs.point_ids.push_back(i);
      obs.uv.emplace_back(corners[i].x, corners[i].y);
    }
    return obs;
  }

  std::optional<TargetObservation> detectAprilGrid(const GrayImageView& view,
                                                   const cv::Mat& gray) const {
    const std::vector<TagDetection> tags = apriltag->detect(view);
    TargetObservation obs;
    obs.width = view.width;
    obs.height = view.height;
    std::map<int, int> seen;
    for (const TagDetection& tag : tags) ++seen[tag.id];
    std::vector<cv::Point2f> corners;
    int tag_count = 0;
    for (const TagDetection& tag : tags) {
      const int index = tag.id - target.first_id;
      if (index < 0 || index >= target.rows * target.cols || seen[tag.id] != 1) continue;
      ++tag_count;
      for (int k = 0; k < 4; ++k) {
        obs.point_ids.push_back(4 * index + k);
        corners.emplace_back(static_cast<float>(tag.corners[k].x()),
                             static_cast<float>(tag.corners[k].y()));
      }
    }
    if (tag_count < std::max(1, options.min_tags)) return std::nullopt;
    if (options.subpixel) {
      // A tag corner is an L-corner of the black border; one bit is 1/8 of the tag edge, so a
      // window of ~1/20 of the edge stays inside the border and the white surround.
      const int adaptive = subpixelHalfWindow(corners, 1.0 / 20.0, 0);
      const int half = options.subpixel_half_window > 0
                           ? std::min(adaptive, options.subpixel_half_window)
                           : adaptive;
      cv::cornerSubPix(gray, corners, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
    }
    for (const auto& p : corners) obs.uv.emplace_back(p.x, p.y);
    return obs;
  }
};

TargetDetector::TargetDetector(const CalibrationTarget& target,
                               const TargetDetectorOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->target = target;
  impl_->options = options;
  if (target.type == TargetType::kAprilGrid) {
    impl_->apriltag = std::make_unique<AprilTagDetector>(options.apriltag);
  }
}

TargetDetector::~TargetDetector() = default;
TargetDetector::TargetDetector(TargetDetector&&) noexcept = default;
TargetDetector& TargetDetector::operator=(TargetDetector&&) noexcept = default;

const CalibrationTarget& TargetDetector::target() const { return impl_->target; }

std::optional<TargetObservation> TargetDetector::detect(const GrayImageView& image) {
  if (image.data == nullptr || image.width <= 0 || image.height <= 0) return std::nullopt;
  const cv::Mat gray = wrap(image);
  if (impl_->target.type == TargetType::kChessboard) return impl_->detectChessboard(gray);
  return impl_->detectAprilGrid(image, gray);
}

std::vector<std::string> listImageFiles(const std::string& dir_or_glob) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  std::error_code ec;
  if (fs::is_directory(dir_or_glob, ec)) {
    static const char* kExtensions[] = {".png", ".jpg",  ".jpeg", ".bmp",
                                        ".tif", ".tiff", ".pgm",  ".ppm"};
    for (const auto& entry : fs::directory_iterator(dir_or_glob, ec)) {
      if (!entry.is_regular_file()) continue;
      std::string ext = entry.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(),
                     [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
      for (const char* known : kExtensions)
        if (ext == known) files.push_back(entry.path().string());
    }
  } else {
    glob_t matches{};
    if (glob(dir_or_glob.c_str(), 0, nullptr, &matches) == 0) {
      for (std::size_t i = 0; i < matches.gl_pathc; ++i) files.emplace_back(matches.gl_pathv[i]);
    }
    globfree(&matches);
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    throw Error(dir_or_glob,
                "no image files found (expected a folder of png/jpg images or a glob)");
  }
  return files;
}

}  // namespace samfov
