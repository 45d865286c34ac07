// AprilTag corners on images of src/samfov/render (EGL/GLES3), against the true projection of
// the tag corners, in OpenCV's pixel convention (cam0 1280x960 with its lens distortion).
#include <gtest/gtest.h>

#include "rendered_views.hpp"

#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_model.hpp"
#include "samfov/perception/tag_corner_refinement.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov {
namespace {

using test::cam0;
using test::cameraAround;
using test::viewOf;

/// Corner errors against the true projection: RMS, worst, count within 0.15 px.
struct CornerStats {
  int n = 0, within = 0;
  double sum2 = 0.0, worst = 0.0;
  void add(double e) {
    ++n;
    sum2 += e * e;
    worst = std::max(worst, e);
    within += e < 0.15;
  }
  double rms() const { return n > 0 ? std::sqrt(sum2 / n) : 0.0; }
};

struct View {
  double range, elevation_deg, azimuth_deg;
};

/// One way of getting corners: libapriltag's (refine_edges on/off) or refined, with or without
/// the lens undistortion.
struct Variant {
  std::string name;
  bool refine_edges = true;
  bool refine_corners = false;
  bool lens = false;
};

const std::vector<Variant>& variants() {
  static const std::vector<Variant> v = {{"raw, refine_edges off", false, false, false},
                                         {"raw, refine_edges on", true, false, false},
                                         {"refined, image pixels", true, true, false},
                                         {"refined, undistorted", true, true, true}};
  return v;
}

/// Measures every variant at decimate 1 and 2 on renders of `views`, prints a table (per
/// variant, decimate and view) and returns the stats per (variant, decimate); `raw_offset`
/// accumulates libapriltag's raw corner minus the true projection.
std::vector<std::vector<CornerStats>> measure(const char* label, const std::vector<View>& views,
                                              bool distort, double noise_std,
                                              Eigen::Vector2d* raw_offset, int* raw_count) {
  const RobotModel model = loadUrdf(defaultUrdfPath());
  const Scene scene = loadScene(defaultScenePath());
  const SceneRenderer renderer(model, scene);
  CameraModel cam = cam0();
  if (!distort) cam.distortion = {0, 0, 0, 0, 0};
  RenderOptions options;
  options.draw_robot = false;
  options.supersample = 4;
  options.distort = distort;
  options.noise_std = noise_std;
  const std::vector<double> decimates = {1.0, 2.0};
  std::vector<std::vector<CornerStats>> total(variants().size(),
                                              std::vector<CornerStats>(decimates.size()));
  std::printf("[%s] %-24s dec  range  elev  azim | rms px  worst px  within0.15  (worst corner)\n",
              label, "variant");
  for (const View& view : views) {
    const RenderResult image =
        renderer.render(cam, cameraAround(scene, view.range, view.elevation_deg, view.azimuth_deg),
                        VectorN::Zero(), options);
    for (std::size_t v = 0; v < variants().size(); ++v) {
      const Variant& variant = variants()[v];
      for (std::size_t di = 0; di < decimates.size(); ++di) {
        AprilTagParams params;
        params.decimate = decimates[di];
        params.refine_edges = variant.refine_edges;
        params.refine_corners = variant.refine_corners;
        AprilTagDetector detector(params);
        if (variant.lens) detector.setLensUndistortion(lensUndistortionOf(cam));
        const auto detections = detector.detect(viewOf(image));
        EXPECT_EQ(detections.size(), scene.tags.size())
            << label << " range " << view.range << " " << variant.name;
        CornerStats stats;
        int worst_id = -1, worst_k = -1;
        for (const TagDetection& d : detections) {
          EXPECT_TRUE(image.T_C_tag.count(d.id)) << d.id;
          EXPECT_EQ(d.corners_refined, variant.refine_corners) << label << " tag " << d.id;
          if (!image.T_C_tag.count(d.id)) continue;
          const auto corners = tagCornersInTag(scene.findTag(d.id)->size_m);
          for (int k = 0; k < 4; ++k) {
            Eigen::Vector2d uv;
            EXPECT_TRUE(project(cam, image.T_C_tag.at(d.id) * corners[k], &uv));
            const double e = (d.corners[k] - uv).norm();
            if (e > stats.worst) worst_id = d.id, worst_k = k;
            stats.add(e);
            total[v][di].add(e);
            if (v == 1 && raw_offset != nullptr) {  // raw, refine_edges on
              *raw_offset += d.corners[k] + Eigen::Vector2d::Constant(kLibApriltagPixelOffset) - uv;
              ++*raw_count;
            }
          }
        }
        std::printf(
            "[%s] %-24s %3.0f  %5.2f  %4.0f  %4.0f | %.4f  %.4f    %2d/%2d     (tag %d c%d)\n",
            label, variant.name.c_str(), decimates[di], view.range, view.elevation_deg,
            view.azimuth_deg, stats.rms(), stats.worst, stats.within, stats.n, worst_id, worst_k);
      }
    }
  }
  for (std::size_t v = 0; v < variants().size(); ++v) {
    for (std::size_t di = 0; di < decimates.size(); ++di) {
      const CornerStats& s = total[v][di];
      std::printf(
          "[%s] TOTAL %-24s dec %.0f: %d corners, rms %.4f px, worst %.4f px, %d within "
          "0.15 px\n",
          label, variants()[v].name.c_str(), decimates[di], s.n, s.rms(), s.worst, s.within);
    }
  }
  return total;
}

enum VariantIndex { kRawEdgesOff = 0, kRawEdgesOn = 1, kRefinedImage = 2, kRefinedUndistorted = 3 };

TEST(RenderedTagCorners, WithinPoint15PxOfTrueProjection) {
  // The scene renderer's box tags (cam0 with its distortion), against the true projection of
  // the tag corners at the render's own T_C_tag.
  Eigen::Vector2d raw_offset = Eigen::Vector2d::Zero();
  int raw_count = 0;
  const auto stats = measure("corners", {{0.8, 60, 190}, {1.0, 45, 230}, {1.2, 70, 160}}, true, 0.0,
                             &raw_offset, &raw_count);
  raw_offset /= std::max(1, raw_count);
  // libapriltag's raw corners are half a pixel off OpenCV's convention.
  EXPECT_NEAR(raw_offset.x(), 0.5, 0.05);
  EXPECT_NEAR(raw_offset.y(), 0.5, 0.05);
  std::printf("[corners] libapriltag raw offset (%.4f, %.4f) px\n", raw_offset.x(), raw_offset.y());
  // The refinement (refine_corners on), in image pixels (no lens given) and undistorted.
  for (int v : {kRefinedImage, kRefinedUndistorted}) {
    for (const CornerStats& s : stats[v]) {
      EXPECT_EQ(s.n, 48);
      EXPECT_LT(s.worst, 0.15) << variants()[v].name;
      EXPECT_LT(s.rms(), 0.06) << variants()[v].name;
      EXPECT_EQ(s.within, s.n);
    }
  }
}

TEST(RenderedTagCorners, PinholeRenderTagEdgesAreWhereTheyProject) {
  // Without the lens distortion (the renderer's pinhole image, box-filtered supersamples), the
  // refined corners isolate the renderer's own tag geometry from the detector's quad fit.
  const auto stats = measure("pinhole", {{0.8, 60, 190}, {1.0, 45, 230}, {1.2, 70, 160}}, false,
                             0.0, nullptr, nullptr);
  for (const CornerStats& s : stats[kRefinedImage]) {
    EXPECT_EQ(s.n, 48);
    EXPECT_LT(s.worst, 0.03);
  }
}

TEST(RenderedTagCorners, SteepAndFarViewsWithinPoint15Px) {
  // Views cam0 can have of the box from the platform at 0.8-1.5 m: down to 30 deg elevation
  // (tags seen 60 deg off their normal, foreshortened to half their width) and 1.5 m range,
  // with sensor noise (2 grey levels RMS, as in the box-pose test).
  const auto stats =
      measure("steep", {{1.5, 30, 200}, {1.4, 35, 120}, {0.9, 30, 250}, {1.5, 50, 300}}, true, 2.0,
              nullptr, nullptr);
  for (int v : {kRefinedImage, kRefinedUndistorted}) {
    for (const CornerStats& s : stats[v]) {
      EXPECT_EQ(s.n, 64);
      EXPECT_LT(s.worst, 0.15) << variants()[v].name;
      EXPECT_LT(s.rms(), 0.06) << variants()[v].name;
    }
  }
}

}  // namespace
}  // namespace samfov
