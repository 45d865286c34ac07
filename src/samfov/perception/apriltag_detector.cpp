#include "samfov/perception/apriltag_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>

#include <apriltag/apriltag.h>
#include <Eigen/Geometry>

#include "samfov/core/error.hpp"
#include "samfov/perception/apriltag_family.hpp"
#include "samfov/perception/tag_corner_refinement.hpp"

namespace samfov {
namespace {

void validate(const AprilTagParams& p) {
  const std::vector<std::string> families = supportedAprilTagFamilies();
  if (std::find(families.begin(), families.end(), p.family) == families.end()) {
    std::string names;
    for (const std::string& name : families) names += (names.empty() ? "" : ", ") + name;
    throw Error("apriltag",
                "family: unsupported '" + p.family + "' (expected one of " + names + ")");
  }
  if (!std::isfinite(p.decimate) || p.decimate < 1.0 || p.decimate > 16.0) {
    throw Error("apriltag",
                "decimate: expected a number in [1, 16], got " + std::to_string(p.decimate));
  }
  if (!std::isfinite(p.sigma) || p.sigma < 0.0 || p.sigma > 20.0) {
    throw Error("apriltag", "sigma: expected a number in [0, 20], got " + std::to_string(p.sigma));
  }
  if (p.threads < 1 || p.threads > 64) {
    throw Error("apriltag",
                "threads: expected an integer in [1, 64], got " + std::to_string(p.threads));
  }
  if (!std::isfinite(p.decode_sharpening) || p.decode_sharpening < 0.0 ||
      p.decode_sharpening > 10.0) {
    throw Error("apriltag", "decode_sharpening: expected a number in [0, 10]");
  }
  // libapriltag builds a quick-decode table that grows combinatorially with the bits corrected.
  if (p.max_hamming < 0 || p.max_hamming > 3) {
    throw Error("apriltag",
                "max_hamming: expected an integer in [0, 3], got " + std::to_string(p.max_hamming));
  }
}

bool detectionLess(const TagDetection& a, const TagDetection& b) {
  if (a.id != b.id) return a.id < b.id;
  for (int k = 0; k < 4; ++k) {
    if (a.corners[k].x() != b.corners[k].x()) return a.corners[k].x() < b.corners[k].x();
    if (a.corners[k].y() != b.corners[k].y()) return a.corners[k].y() < b.corners[k].y();
  }
  return false;
}

}  // namespace

struct AprilTagDetector::Impl {
  AprilTagParams params;
  AprilTagFamilyPtr family{nullptr, nullptr};
  apriltag_detector_t* detector = nullptr;
  std::vector<std::uint8_t> scratch;  // copy of the input when libapriltag would blur it in place
  LensUndistortion lens;
  CornerRefinementOptions refinement;

  ~Impl() {
    if (detector != nullptr) apriltag_detector_destroy(detector);
  }

  /// Detects in the region of `full` at (x0, y0) of size width x height; the corner refinement
  /// samples `full` itself, so that a crop gives the full frame's answer.
  std::vector<TagDetection> run(const GrayImageView& full, int x0, int y0, int width, int height) {
    std::vector<TagDetection> out;
    if (full.data == nullptr) return out;
    const std::uint8_t* data = full.data + static_cast<std::size_t>(y0) * full.stride + x0;
    const int stride = full.stride;
    const double offset_x = x0, offset_y = y0;
    if (data == nullptr || width <= 0 || height <= 0 || stride < width) return out;
    // libapriltag's fixed-point points limit images to < 32768 pixels per side; its decimation
    // needs a few pixels.
    if (width >= 32768 || height >= 32768 || width < 8 || height < 8) return out;
    const std::uint8_t* pixels = data;
    int pixel_stride = stride;
    // With quad_decimate <= 1 and a blur, libapriltag filters the caller's buffer in place.
    if (params.sigma > 0.0 && params.decimate <= 1.0) {
      scratch.resize(static_cast<std::size_t>(width) * height);
      for (int r = 0; r < height; ++r) {
        std::memcpy(&scratch[static_cast<std::size_t>(r) * width],
                    data + static_cast<std::size_t>(r) * stride, width);
      }
      pixels = scratch.data();
      pixel_stride = width;
    }
    image_u8_t image{width, height, pixel_stride, const_cast<std::uint8_t*>(pixels)};
    zarray_t* detections = apriltag_detector_detect(detector, &image);
    const double shift = kLibApriltagPixelOffset;
    for (int i = 0; i < zarray_size(detections); ++i) {
      apriltag_detection_t* det = nullptr;
      zarray_get(detections, i, &det);
      if (det->hamming > params.max_hamming) continue;
      TagDetection d;
      d.id = det->id;
      d.hamming = det->hamming;
      d.decision_margin = det->decision_margin;
      for (int k = 0; k < 4; ++k) {
        d.corners[k] = {det->p[k][0] - shift + offset_x, det->p[k][1] - shift + offset_y};
      }
      d.center = {det->c[0] - shift + offset_x, det->c[1] - shift + offset_y};
      Eigen::Matrix3d H;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) H(r, c) = MATD_EL(det->H, r, c);
      }
      Eigen::Matrix3d to_output = Eigen::Matrix3d::Identity();
      to_output(0, 2) = offset_x - shift;
      to_output(1, 2) = offset_y - shift;
      d.H = to_output * H;
      if (params.refine_corners) {
        const bool mapped = lens.undistort && lens.distort;
        if (refineQuadCorners(full, &d.corners, refinement, mapped ? &lens : nullptr).ok) {
          d.corners_refined = true;
          d.H = homographyFromTagCorners(d.corners);
          d.center = (d.H * Eigen::Vector3d::UnitZ()).hnormalized();
        }
      }
      out.push_back(d);
    }
    apriltag_detections_destroy(detections);
    std::sort(out.begin(), out.end(), detectionLess);
    return out;
  }
};

AprilTagDetector::AprilTagDetector(const AprilTagParams& params) : impl_(std::make_unique<Impl>()) {
  validate(params);
  impl_->params = params;
  impl_->family = createAprilTagFamily(params.family);
  impl_->detector = apriltag_detector_create();
  if (impl_->family == nullptr || impl_->detector == nullptr) {
    throw Error("apriltag", "family: could not create '" + params.family + "'");
  }
  apriltag_detector_add_family_bits(impl_->detector, impl_->family.get(), params.max_hamming);
  impl_->detector->quad_decimate = static_cast<float>(params.decimate);
  impl_->detector->quad_sigma = static_cast<float>(params.sigma);
  impl_->detector->nthreads = params.threads;
  impl_->detector->refine_edges = params.refine_edges;
  impl_->detector->decode_sharpening = params.decode_sharpening;
  impl_->refinement.border_bits = impl_->family->width_at_border;
}

AprilTagDetector::~AprilTagDetector() = default;
AprilTagDetector::AprilTagDetector(AprilTagDetector&&) noexcept = default;
AprilTagDetector& AprilTagDetector::operator=(AprilTagDetector&&) noexcept = default;

const AprilTagParams& AprilTagDetector::params() const { return impl_->params; }

void AprilTagDetector::setLensUndistortion(LensUndistortion lens) { impl_->lens = std::move(lens); }

std::vector<TagDetection> AprilTagDetector::detect(const GrayImageView& image) {
  if (image.stride < image.width) return {};
  return impl_->run(image, 0, 0, image.width, image.height);
}

std::vector<TagDetection> AprilTagDetector::detectInRegion(const GrayImageView& image, int x0,
                                                           int y0, int w, int h) {
  if (image.data == nullptr || image.width <= 0 || image.height <= 0) return {};
  const int align = std::max(1, static_cast<int>(std::lround(4.0 * impl_->params.decimate)));
  int x1 = std::min(image.width, x0 + w);
  int y1 = std::min(image.height, y0 + h);
  x0 = std::max(0, x0);
  y0 = std::max(0, y0);
  x0 -= x0 % align;
  y0 -= y0 % align;
  if (x1 <= x0 || y1 <= y0) return {};
  if (image.stride < image.width) return {};
  return impl_->run(image, x0, y0, x1 - x0, y1 - y0);
}

}  // namespace samfov
