// The closed-loop mode (loopRenderOptions: supersample 1, CPU lens remap, fast noise, colour
// only): tag corners stay as accurate as in the 3x default render, the reusing render overload
// gives the same images as the allocating one, seeds reproduce images, the CPU remap agrees with
// GL's resolve pass, and the fast noise has the requested spread.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "render_test_util.hpp"
#include "samfov/core/error.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/perception/camera_model.hpp"
#include "samfov/perception/tag_corner_refinement.hpp"
#include "samfov/render/image_effects.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov {
namespace {

CameraModel cam0() {
  return loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
}
CameraModel cam1() {
  return loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam1.yaml");
}

/// Camera pose in W at `range` from the box origin, `elevation` above its top face, azimuth.
Eigen::Isometry3d cameraAround(const Scene& scene, double range, double elevation_deg,
                               double azimuth_deg) {
  const double el = elevation_deg * M_PI / 180, az = azimuth_deg * M_PI / 180;
  const Eigen::Vector3d target = scene.T_W_O.translation();
  const Eigen::Vector3d p =
      target + range * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                       std::sin(el));
  const Eigen::Vector3d z = (target - p).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = p;
  return T;
}

VectorN zeroQ() { return VectorN::Zero(); }

class LoopModeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = loadUrdf(defaultUrdfPath());
    scene_ = loadScene(defaultScenePath());
    SAMFOV_REQUIRE_RENDER(renderer_ = std::make_unique<SceneRenderer>(model_, scene_));
  }
  RobotModel model_;
  Scene scene_;
  std::unique_ptr<SceneRenderer> renderer_;
};

struct CornerStats {
  int n = 0;
  double sum2 = 0.0, worst = 0.0;
  void add(double e) {
    ++n;
    sum2 += e * e;
    worst = std::max(worst, e);
  }
  double rms() const { return n > 0 ? std::sqrt(sum2 / n) : 0.0; }
};

// Refined corners (the mission's detector settings: decimate 2, refine_corners, the lens) of
// every tag against the projection of its true corners at the render's own T_C_tag.
void addCornerErrors(const RenderResult& image, const CameraModel& cam, const Scene& scene,
                     CornerStats* stats) {
  AprilTagParams params;
  params.family = scene.family;
  params.decimate = 2.0;
  params.refine_corners = true;
  AprilTagDetector detector(params);
  detector.setLensUndistortion(lensUndistortionOf(cam));
  const auto detections =
      detector.detect({image.gray.data(), image.width, image.height, image.width});
  EXPECT_EQ(detections.size(), scene.tags.size());
  for (const TagDetection& d : detections) {
    ASSERT_TRUE(image.T_C_tag.count(d.id)) << d.id;
    EXPECT_TRUE(d.corners_refined) << "tag " << d.id;
    const auto corners = tagCornersInTag(scene.findTag(d.id)->size_m);
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(project(cam, image.T_C_tag.at(d.id) * corners[k], &uv));
      stats->add((d.corners[k] - uv).norm());
    }
  }
}

TEST_F(LoopModeTest, TagCornersAsAccurateAsTheDefaultRender) {
  ASSERT_TRUE(renderer_);
  const CameraModel cam = cam0();
  struct View {
    double range, elevation_deg, azimuth_deg;
  };
  // Near and far, steep and frontal views of the box from where cam0 can be.
  const std::vector<View> views = {{0.8, 60, 190}, {1.5, 30, 200}, {1.0, 45, 230}};
  RenderOptions loop = loopRenderOptions();
  loop.noise_std = 2.0;
  loop.draw_robot = false;
  RenderOptions exact;
  exact.noise_std = 2.0;
  exact.draw_robot = false;
  CornerStats loop_stats, exact_stats;
  RenderResult image;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const View& v = views[i];
    const Eigen::Isometry3d T_W_C = cameraAround(scene_, v.range, v.elevation_deg, v.azimuth_deg);
    loop.seed = exact.seed = 100 + i;
    CornerStats loop_view, exact_view;
    SAMFOV_REQUIRE_RENDER(renderer_->render(cam, T_W_C, zeroQ(), loop, &image));
    addCornerErrors(image, cam, scene_, &loop_view);
    SAMFOV_REQUIRE_RENDER(image = renderer_->render(cam, T_W_C, zeroQ(), exact));
    addCornerErrors(image, cam, scene_, &exact_view);
    std::printf(
        "[loop corners] range %.1f elev %2.0f azim %3.0f | loop rms %.4f worst %.4f px | "
        "3x rms %.4f worst %.4f px\n",
        v.range, v.elevation_deg, v.azimuth_deg, loop_view.rms(), loop_view.worst, exact_view.rms(),
        exact_view.worst);
    for (CornerStats* total : {&loop_stats, &exact_stats}) {
      const CornerStats& view = total == &loop_stats ? loop_view : exact_view;
      total->n += view.n;
      total->sum2 += view.sum2;
      total->worst = std::max(total->worst, view.worst);
    }
  }
  std::printf(
      "[loop corners] TOTAL %d corners: loop rms %.4f worst %.4f px, 3x default rms %.4f "
      "worst %.4f px\n",
      loop_stats.n, loop_stats.rms(), loop_stats.worst, exact_stats.rms(), exact_stats.worst);
  ASSERT_EQ(loop_stats.n, static_cast<int>(4 * scene_.tags.size() * views.size()));
  ASSERT_EQ(exact_stats.n, loop_stats.n);
  // Measured (noise 2 grey levels, seeds 100..102, llvmpipe): loop rms 0.019, worst 0.038 px;
  // 3x default rms 0.016, worst 0.040 px.
  EXPECT_LT(loop_stats.rms(), 0.05);
  EXPECT_LT(loop_stats.worst, 0.12);
  EXPECT_LT(loop_stats.rms(), 2.0 * exact_stats.rms());
  EXPECT_LT(loop_stats.worst, 2.5 * exact_stats.worst);
}

TEST_F(LoopModeTest, ReusedResultGivesTheSameImagesAsTheAllocatingRender) {
  ASSERT_TRUE(renderer_);
  const CameraModel c0 = cam0(), c1 = cam1();
  const Eigen::Isometry3d T0 = cameraAround(scene_, 1.0, 50, 200);
  const Eigen::Isometry3d T1 = cameraAround(scene_, 0.6, 70, 170);
  for (const bool with_labels : {false, true}) {
    RenderOptions options = loopRenderOptions();
    options.noise_std = 2.0;
    options.seed = 42;
    options.want_labels = with_labels;
    RenderResult reused;
    // Fill it first with another camera (other size, other lens), then with c0.
    SAMFOV_REQUIRE_RENDER(renderer_->render(c1, T1, zeroQ(), options, &reused));
    EXPECT_EQ(reused.width, c1.width);
    SAMFOV_REQUIRE_RENDER(renderer_->render(c0, T0, zeroQ(), options, &reused));
    RenderResult fresh;
    SAMFOV_REQUIRE_RENDER(fresh = renderer_->render(c0, T0, zeroQ(), options));
    EXPECT_EQ(reused.width, fresh.width);
    EXPECT_EQ(reused.height, fresh.height);
    EXPECT_TRUE(reused.gray == fresh.gray);
    EXPECT_TRUE(reused.rgb == fresh.rgb);
    EXPECT_TRUE(reused.labels == fresh.labels);
    EXPECT_EQ(reused.labels.size(), with_labels ? fresh.gray.size() : 0u);
    EXPECT_TRUE(reused.depth_m.empty());
    EXPECT_TRUE(reused.T_C_O.isApprox(fresh.T_C_O, 0.0));
    EXPECT_EQ(reused.T_C_tag.size(), scene_.tags.size());
    // The same seed again (after the other camera): the same image; another seed: another noise.
    SAMFOV_REQUIRE_RENDER(renderer_->render(c1, T1, zeroQ(), options, &reused));
    SAMFOV_REQUIRE_RENDER(renderer_->render(c0, T0, zeroQ(), options, &reused));
    EXPECT_TRUE(reused.gray == fresh.gray);
    EXPECT_TRUE(reused.rgb == fresh.rgb);
    options.seed = 43;
    SAMFOV_REQUIRE_RENDER(renderer_->render(c0, T0, zeroQ(), options, &reused));
    EXPECT_FALSE(reused.gray == fresh.gray);
  }
  // The default options through the reusing overload too (the GL resolve path, exact noise).
  RenderOptions defaults;
  defaults.noise_std = 1.0;
  defaults.seed = 5;
  RenderResult reused, fresh;
  SAMFOV_REQUIRE_RENDER(renderer_->render(c0, T0, zeroQ(), loopRenderOptions(), &reused));
  SAMFOV_REQUIRE_RENDER(renderer_->render(c1, T1, zeroQ(), defaults, &reused));
  SAMFOV_REQUIRE_RENDER(fresh = renderer_->render(c1, T1, zeroQ(), defaults));
  EXPECT_TRUE(reused.gray == fresh.gray);
  EXPECT_TRUE(reused.rgb == fresh.rgb);
  EXPECT_TRUE(reused.labels == fresh.labels);
  EXPECT_TRUE(reused.depth_m == fresh.depth_m);
}

TEST_F(LoopModeTest, CpuRemapAgreesWithTheGlResolvePass) {
  ASSERT_TRUE(renderer_);
  for (const bool distort : {true, false}) {
    const CameraModel cam = cam0();
    const Eigen::Isometry3d T_W_C = cameraAround(scene_, 0.9, 55, 210);
    RenderOptions cpu = loopRenderOptions();
    cpu.distort = distort;
    cpu.want_depth = cpu.want_labels = true;
    cpu.exposure = 1.2;  // some clipping
    RenderOptions gl = cpu;
    gl.fast_remap = false;
    RenderResult a, b;
    SAMFOV_REQUIRE_RENDER(renderer_->render(cam, T_W_C, zeroQ(), cpu, &a));
    SAMFOV_REQUIRE_RENDER(renderer_->render(cam, T_W_C, zeroQ(), gl, &b));
    ASSERT_EQ(a.gray.size(), b.gray.size());
    int gray_off = 0, gray_worst = 0, label_off = 0;
    double depth_worst = 0.0;
    for (std::size_t i = 0; i < a.gray.size(); ++i) {
      const int d = std::abs(int(a.gray[i]) - int(b.gray[i]));
      gray_off += d > 0;
      gray_worst = std::max(gray_worst, d);
      if (a.labels[i] != b.labels[i]) {
        ++label_off;
      } else if (b.depth_m[i] > 0.0f) {
        depth_worst = std::max(depth_worst, std::abs(double(a.depth_m[i]) / b.depth_m[i] - 1.0));
      }
    }
    const double n = static_cast<double>(a.gray.size());
    std::printf(
        "[cpu remap] distort %d: grey differs at %.4f%% (worst %d), labels at %.5f%%, "
        "depth worst %.2e relative\n",
        distort, 100.0 * gray_off / n, gray_worst, 100.0 * label_off / n, depth_worst);
    EXPECT_LE(gray_worst, 2);  // on steep edges (llvmpipe's bilinear weights are 8-bit)
    EXPECT_LT(gray_off / n, 0.02);
    EXPECT_LT(label_off / n, 1e-4);
    EXPECT_LT(depth_worst, 1e-4);
    // Colour only on the GL path (RGBA8 output, no ground-truth buffer) gives the very same grey
    // levels as its ground-truth variant.
    RenderOptions gl_colour = gl;
    gl_colour.want_depth = gl_colour.want_labels = false;
    RenderResult c;
    SAMFOV_REQUIRE_RENDER(renderer_->render(cam, T_W_C, zeroQ(), gl_colour, &c));
    EXPECT_TRUE(c.gray == b.gray);
    EXPECT_TRUE(c.rgb == b.rgb);
    EXPECT_TRUE(c.labels.empty() && c.depth_m.empty());
  }
}

TEST_F(LoopModeTest, OptionsSelectTheBuffers) {
  ASSERT_TRUE(renderer_);
  const RenderOptions loop = loopRenderOptions();
  EXPECT_EQ(loop.supersample, 1);
  EXPECT_TRUE(loop.fast_noise && loop.fast_remap && loop.want_rgb && loop.distort);
  EXPECT_FALSE(loop.want_depth || loop.want_labels);
  const RenderOptions defaults;
  EXPECT_EQ(defaults.supersample, 3);
  EXPECT_FALSE(defaults.fast_noise || defaults.fast_remap);
  EXPECT_TRUE(defaults.want_rgb && defaults.want_depth && defaults.want_labels);

  const CameraModel cam = cam1();
  const Eigen::Isometry3d T_W_C = cameraAround(scene_, 0.7, 60, 200);
  RenderOptions options = loop;
  options.want_rgb = false;
  options.want_depth = true;
  RenderResult r;
  SAMFOV_REQUIRE_RENDER(renderer_->render(cam, T_W_C, zeroQ(), options, &r));
  const std::size_t n = static_cast<std::size_t>(cam.width) * cam.height;
  EXPECT_EQ(r.gray.size(), n);
  EXPECT_TRUE(r.rgb.empty());
  EXPECT_TRUE(r.labels.empty());
  ASSERT_EQ(r.depth_m.size(), n);
  // The box's top face is seen at the image centre, about 0.7 m away.
  const float z = r.depthAt(cam.width / 2, cam.height / 2);
  EXPECT_GT(z, 0.5f);
  EXPECT_LT(z, 0.8f);
  EXPECT_THROW(renderer_->render(cam, T_W_C, zeroQ(), options, nullptr), Error);
}

TEST(FastNoise, UnitVarianceSymmetricAndSeeded) {
  const auto& table = render_detail::FastGaussianStream::table();
  for (std::size_t i = 0; i < table.size(); ++i) {
    EXPECT_EQ(table[i], -table[table.size() - 1 - i]);
    if (i > 0) {
      EXPECT_GE(table[i], table[i - 1]);
    }
  }
  render_detail::FastGaussianStream a(7), b(7), c(8);
  constexpr int kSamples = 1 << 20;
  int differ = 0;
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const double x = a.next();
    EXPECT_EQ(x, b.next());
    differ += x != c.next();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  const double mean = sum / kSamples, var = sum2 / kSamples - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.005);
  EXPECT_NEAR(var, 1.0, 0.01);
  EXPECT_NEAR(sum4 / kSamples, 3.0, 0.1);  // a Gaussian's kurtosis
  EXPECT_GT(differ, kSamples * 0.99);
  EXPECT_LT(table.back(), 3.8f);
  EXPECT_GT(table.back(), 3.4f);
}

TEST_F(LoopModeTest, FastNoiseHasTheSpreadOfTheExactNoiseInTheImage) {
  ASSERT_TRUE(renderer_);
  const CameraModel cam = cam1();
  const Eigen::Isometry3d T_W_C = cameraAround(scene_, 0.8, 60, 190);
  RenderOptions options = loopRenderOptions();
  RenderResult clean;
  SAMFOV_REQUIRE_RENDER(renderer_->render(cam, T_W_C, zeroQ(), options, &clean));
  options.noise_std = 3.0;
  options.seed = 9;
  // Noisy minus clean grey levels, away from clipping. Their mean is not 0 (the clean image's
  // rounding of the luma is not centred), but it is the same for both generators.
  auto moments = [&](bool fast, double* mean, double* sd) {
    options.fast_noise = fast;
    RenderResult noisy;
    SAMFOV_REQUIRE_RENDER(renderer_->render(cam, T_W_C, zeroQ(), options, &noisy));
    double sum = 0.0, sum2 = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < clean.gray.size(); ++i) {
      if (clean.gray[i] < 20 || clean.gray[i] > 235) continue;
      const double d = double(noisy.gray[i]) - clean.gray[i];
      sum += d;
      sum2 += d * d;
      ++n;
    }
    ASSERT_GT(n, 100000);
    *mean = sum / n;
    *sd = std::sqrt(sum2 / n - *mean * *mean);
  };
  double fast_mean = 0, fast_sd = 0, exact_mean = 0, exact_sd = 0;
  moments(true, &fast_mean, &fast_sd);
  moments(false, &exact_mean, &exact_sd);
  std::printf("[fast noise] noisy - clean: fast mean %.4f sd %.4f, exact mean %.4f sd %.4f\n",
              fast_mean, fast_sd, exact_mean, exact_sd);
  // The rounding of either image adds 1/12 grey level^2 of variance.
  EXPECT_NEAR(fast_sd, std::sqrt(9.0 + 2.0 / 12.0), 0.05);
  EXPECT_NEAR(fast_sd, exact_sd, 0.04);
  EXPECT_NEAR(fast_mean, exact_mean, 0.04);
}

}  // namespace
}  // namespace samfov
