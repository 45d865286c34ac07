// Perception timings: full-frame AprilTag detection (the plain libapriltag detector, the peer)
// against ROI-tracked detection, on real images (ViSP's 640x480 photo, a Swarmathon photo) and on
// a rendered 1280x960 cam0 sequence of the box top (exact rasteriser of the unit tests), and the
// cost of the sub-pixel corner refinement (refine_corners) per tag.
#include <benchmark/benchmark.h>

#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/image_io.hpp"
#include "samfov/perception/tag_corner_refinement.hpp"
#include "samfov/perception/tracked_detector.hpp"
#include "unit/perception/synthetic_scene.hpp"

namespace samfov {
namespace {

const std::string kData = std::string(SAMFOV_SOURCE_DIR) + "/datasets/third_party/";

/// Ping-pong sequence (no jump at the wrap) of the box top seen by cam0 at 1.2 m, sweeping.
const std::vector<GrayImage>& renderedSequence() {
  static const std::vector<GrayImage> frames = [] {
    const CameraModel cam =
        loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
    const Scene scene = loadScene(defaultScenePath());
    std::vector<GrayImage> out;
    const int n = 8;
    for (int i = 0; i < n; ++i) {
      const Eigen::Isometry3d T_C_O = test::cameraLookingAtBox(
          1.2, 55 * M_PI / 180, (200 + 1.0 * i) * M_PI / 180, Eigen::Vector3d(0.002 * i, 0.0, 0.0));
      out.push_back(test::renderBoxTop(cam, scene, T_C_O, {}, 2.0, 3));
    }
    for (int i = n - 2; i > 0; --i) out.push_back(out[i]);
    return out;
  }();
  return frames;
}

const GrayImage& realImage(int which) {
  static const GrayImage visp = loadGrayImage(kData + "visp-apriltag/AprilTag.png");
  static const GrayImage swarm =
      loadGrayImage(kData + "apriltag-swarmathon/34139872896_defdb2f8d9_c.jpg");
  return which == 0 ? visp : swarm;
}

/// range(0): decimate; refine_corners is the default (off) unless the benchmark sets it.
AprilTagParams paramsFor(const benchmark::State& state) {
  AprilTagParams p;
  p.decimate = static_cast<double>(state.range(0));
  return p;
}

/// One tag's corner refinement per iteration (cycling over the image's raw detections).
/// range(0): 0 = rendered cam0 frame (4 tags, ~100 px), 1 = ViSP photo (12 tags, ~45 px);
/// range(1): 1 = fit in undistorted pixels through cam0's lens maps.
void BM_RefineCorners_PerTag(benchmark::State& state) {
  const bool rendered = state.range(0) == 0;
  const GrayImage& image = rendered ? renderedSequence()[0] : realImage(0);
  AprilTagParams raw;
  raw.decimate = 2.0;
  raw.refine_corners = false;
  const auto detections = AprilTagDetector(raw).detect(image.view());
  const LensUndistortion lens = lensUndistortionOf(
      loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml"));
  const LensUndistortion* maps = state.range(1) == 1 ? &lens : nullptr;
  std::size_t i = 0, failed = 0;
  for (auto _ : state) {
    if (detections.empty()) break;
    auto corners = detections[i++ % detections.size()].corners;
    failed += !refineQuadCorners(image.view(), &corners, CornerRefinementOptions{}, maps).ok;
    benchmark::DoNotOptimize(corners);
  }
  state.counters["tags"] = static_cast<double>(detections.size());
  state.counters["failed"] = static_cast<double>(failed);
}

void BM_FullFrame_Rendered1280x960(benchmark::State& state) {
  const auto& frames = renderedSequence();
  AprilTagParams params = paramsFor(state);
  params.refine_corners = state.range(1) != 0;
  AprilTagDetector detector(params);
  std::size_t i = 0, tags = 0;
  for (auto _ : state) {
    auto d = detector.detect(frames[i++ % frames.size()].view());
    tags += d.size();
    benchmark::DoNotOptimize(d);
  }
  state.counters["tags_per_frame"] = static_cast<double>(tags) / state.iterations();
}

void BM_Tracked_Rendered1280x960(benchmark::State& state) {
  const auto& frames = renderedSequence();
  TrackedTagDetector detector(paramsFor(state));
  detector.detect(frames[0].view());  // acquisition (full frame), not timed
  std::size_t i = 1, tags = 0, full = 0;
  for (auto _ : state) {
    auto d = detector.detect(frames[i++ % frames.size()].view());
    tags += d.size();
    full += detector.lastStats().full_frame;
    benchmark::DoNotOptimize(d);
  }
  state.counters["tags_per_frame"] = static_cast<double>(tags) / state.iterations();
  state.counters["full_frame_fraction"] = static_cast<double>(full) / state.iterations();
}

void BM_FullFrame_Real(benchmark::State& state) {
  const GrayImage& image = realImage(static_cast<int>(state.range(1)));
  AprilTagDetector detector(paramsFor(state));
  for (auto _ : state) benchmark::DoNotOptimize(detector.detect(image.view()));
}

void BM_Tracked_Real(benchmark::State& state) {
  const GrayImage& image = realImage(static_cast<int>(state.range(1)));
  TrackedTagDetector detector(paramsFor(state));
  detector.detect(image.view());
  std::size_t full = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(detector.detect(image.view()));
    full += detector.lastStats().full_frame;
  }
  state.counters["full_frame_fraction"] = static_cast<double>(full) / state.iterations();
}

// Args: decimate, refine_corners.
BENCHMARK(BM_FullFrame_Rendered1280x960)
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Tracked_Rendered1280x960)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
// Args: decimate, image (0: ViSP AprilTag.png 640x480, 12 tags; 1: Swarmathon 799x533 JPEG).
BENCHMARK(BM_FullFrame_Real)
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Tracked_Real)->Args({1, 0})->Args({2, 0})->Args({1, 1})->Unit(benchmark::kMillisecond);
// Args: image (0: rendered cam0 frame, 1: ViSP photo), lens maps (0: image pixels, 1: cam0's).
BENCHMARK(BM_RefineCorners_PerTag)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace samfov

BENCHMARK_MAIN();
