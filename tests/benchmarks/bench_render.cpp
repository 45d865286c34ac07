// Rendering one camera frame: cam0 at 1280x960 with lens distortion and noise (the figure the
// issue asks for), and the parts: without noise, pinhole only, the lens map built on a camera
// change, and cam1 at 640x480; then the closed-loop mode (loopRenderOptions, reused result) for
// cam0, cam1, cam0 with motion blur and both cameras in turn. The CPU column is the whole process
// (llvmpipe rasterises on its own threads), so it is the cost that does not depend on how loaded
// the machine is.
#include <benchmark/benchmark.h>

#include <memory>

#include "samfov/model/kinematics.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "samfov/perception/camera_io.hpp"
#include "samfov/render/lens_map.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace {

using namespace samfov;

struct Fixture {
  RobotModel model = loadUrdf(defaultUrdfPath());
  Scene scene = loadScene(defaultScenePath());
  CameraModel cam0 = loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam0.yaml");
  CameraModel cam1 = loadCameraCalibration(std::string(SAMFOV_SOURCE_DIR) + "/calib/cam1.yaml");
  std::unique_ptr<SceneRenderer> renderer = std::make_unique<SceneRenderer>(model, scene);
  VectorN q;
  Eigen::Isometry3d T_W_C0, T_W_C1;
  Fixture() {
    q << 90, 90, -20, 0, 40, 0, 60, 0;
    q *= M_PI / 180.0;
    RobotData data;
    forwardKinematics(model, data, q);
    T_W_C0 = framePose(model, data, model.platform_frame) * cam0.T_mount_C;
    T_W_C1 = framePose(model, data, model.flange_frame) * cam1.T_mount_C;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void renderFrame(benchmark::State& state, bool cam1, bool distort, double noise) {
  Fixture& f = fixture();
  RenderOptions options;
  options.distort = distort;
  options.noise_std = noise;
  const CameraModel& cam = cam1 ? f.cam1 : f.cam0;
  const Eigen::Isometry3d& T_W_C = cam1 ? f.T_W_C1 : f.T_W_C0;
  f.renderer->render(cam, T_W_C, f.q, options);  // warm-up: lens map, framebuffers
  for (auto _ : state) {
    options.seed += 1;
    RenderResult r = f.renderer->render(cam, T_W_C, f.q, options);
    benchmark::DoNotOptimize(r.gray.data());
  }
}

// The closed-loop mode (loopRenderOptions: supersample 1, CPU lens remap, fast noise, grey + RGB,
// no ground truth) into a reused RenderResult, with distortion and noise as the mission renders.
void renderLoopFrame(benchmark::State& state, bool cam1, double blur_px = 0.0) {
  Fixture& f = fixture();
  RenderOptions options = loopRenderOptions();
  options.noise_std = 2.0;
  options.motion_blur_px = blur_px;
  const CameraModel& cam = cam1 ? f.cam1 : f.cam0;
  const Eigen::Isometry3d& T_W_C = cam1 ? f.T_W_C1 : f.T_W_C0;
  RenderResult r;
  f.renderer->render(cam, T_W_C, f.q, options, &r);  // warm-up: lens map, framebuffers
  for (auto _ : state) {
    options.seed += 1;
    f.renderer->render(cam, T_W_C, f.q, options, &r);
    benchmark::DoNotOptimize(r.gray.data());
  }
}

void BM_RenderCam0_1280x960_Loop(benchmark::State& state) { renderLoopFrame(state, false); }
void BM_RenderCam1_640x480_Loop(benchmark::State& state) { renderLoopFrame(state, true); }
// cam0 while the base yaws (the mission blurs cam0 by yaw rate x exposure x fx).
void BM_RenderCam0_1280x960_LoopBlur4px(benchmark::State& state) {
  renderLoopFrame(state, false, 4.0);
}

// One mission exposure in loop mode: cam0 then cam1 (the caches hold both cameras' lens maps
// and framebuffers, so alternating costs no rebuild).
void BM_RenderLoop_Cam0ThenCam1(benchmark::State& state) {
  Fixture& f = fixture();
  RenderOptions options = loopRenderOptions();
  options.noise_std = 2.0;
  RenderResult r0, r1;
  f.renderer->render(f.cam0, f.T_W_C0, f.q, options, &r0);
  f.renderer->render(f.cam1, f.T_W_C1, f.q, options, &r1);
  for (auto _ : state) {
    options.seed += 2;
    f.renderer->render(f.cam0, f.T_W_C0, f.q, options, &r0);
    f.renderer->render(f.cam1, f.T_W_C1, f.q, options, &r1);
    benchmark::DoNotOptimize(r0.gray.data());
    benchmark::DoNotOptimize(r1.gray.data());
  }
}

void BM_RenderCam0_1280x960_DistortedNoisy(benchmark::State& state) {
  renderFrame(state, false, true, 2.0);
}
void BM_RenderCam0_1280x960_Distorted(benchmark::State& state) {
  renderFrame(state, false, true, 0.0);
}
void BM_RenderCam0_1280x960_Pinhole(benchmark::State& state) {
  renderFrame(state, false, false, 0.0);
}
void BM_RenderCam1_640x480_DistortedNoisy(benchmark::State& state) {
  renderFrame(state, true, true, 2.0);
}
void BM_LensMapCam0_1280x960(benchmark::State& state) {
  const CameraModel& cam = fixture().cam0;
  for (auto _ : state) {
    render_detail::LensMap map = render_detail::buildLensMap(cam, true, cam.width);
    benchmark::DoNotOptimize(map.source.data());
  }
}

BENCHMARK(BM_RenderCam0_1280x960_DistortedNoisy)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_RenderCam0_1280x960_Distorted)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_RenderCam0_1280x960_Pinhole)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_RenderCam1_640x480_DistortedNoisy)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_RenderCam0_1280x960_Loop)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_RenderCam1_640x480_Loop)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_RenderCam0_1280x960_LoopBlur4px)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_RenderLoop_Cam0ThenCam1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_LensMapCam0_1280x960)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
