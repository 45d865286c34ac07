// Calibration timings: intrinsics of the 13 OpenCV sample views (detection and solve apart) and
// the ViSP eye-to-hand solve (8 views, one tag36h11). ceres/0 is cv::calibrateCamera alone
// (plus our residual bookkeeping), the peer of ceres/1.
#include <benchmark/benchmark.h>

#include "samfov/calibration/hand_eye_calibration.hpp"
#include "samfov/calibration/intrinsic_calibration.hpp"
#include "samfov/core/rotation.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov {
namespace {

const std::string kRoot = std::string(SAMFOV_SOURCE_DIR) + "/datasets/third_party";

CalibrationTarget board() {
  return parseCalibrationTarget("{type: chessboard, rows: 6, cols: 9, square_m: 0.025}", "board");
}

const std::vector<CalibrationView>& openCvViews() {
  static const std::vector<CalibrationView> views =
      detectViews(board(), listImageFiles(kRoot + "/opencv-chessboard-left"));
  return views;
}

void BM_IntrinsicsDetect13(benchmark::State& state) {
  const std::vector<std::string> files = listImageFiles(kRoot + "/opencv-chessboard-left");
  for (auto _ : state) benchmark::DoNotOptimize(detectViews(board(), files));
}
BENCHMARK(BM_IntrinsicsDetect13)->Unit(benchmark::kMillisecond);

void BM_IntrinsicsSolve13(benchmark::State& state) {
  IntrinsicOptions options;
  options.fix_aspect = true;
  options.refine = state.range(0) != 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(calibrateIntrinsics(board(), openCvViews(), options));
}
BENCHMARK(BM_IntrinsicsSolve13)->Arg(0)->Arg(1)->ArgName("ceres")->Unit(benchmark::kMillisecond);

void BM_EyeToHandSolveVisp(benchmark::State& state) {
  const CalibrationTarget tag = parseCalibrationTarget(
      "{type: aprilgrid, rows: 1, cols: 1, tag_size_m: 0.048, spacing_ratio: 0, first_id: 10}",
      "tag");
  CameraModel cam;
  cam.width = 640;
  cam.height = 480;
  cam.fx = 607.5931;
  cam.fy = 607.5750;
  cam.cx = 323.4628;
  cam.cy = 243.2553;
  TargetDetector detector(tag);
  std::vector<HandEyeView> views;
  const std::string dir = kRoot + "/visp-hand-eye/data-eye-to-hand";
  for (int i = 1; i <= 8; ++i) {
    HandEyeView v;
    v.name = dir + "/franka_image-" + std::to_string(i) + ".png";
    v.observation = detector.detect(loadGrayImage(v.name).view());
    const yaml::Node data =
        yaml::loadFile(dir + "/franka_pose_rPe_" + std::to_string(i) + ".yaml")["data"];
    double p[6];
    for (int k = 0; k < 6; ++k) p[k] = data.at(k).at(0).asDouble();
    v.T_B_H = makePose(rotationFromThetaU(Eigen::Vector3d(p[3], p[4], p[5])),
                       Eigen::Vector3d(p[0], p[1], p[2]));
    views.push_back(v);
  }
  HandEyeOptions options;
  options.setup = HandEyeSetup::kEyeToHand;
  options.multi_start = state.range(0) != 0;
  for (auto _ : state) benchmark::DoNotOptimize(calibrateHandEye(tag, cam, views, options));
}
BENCHMARK(BM_EyeToHandSolveVisp)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("multi_start")
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace samfov

BENCHMARK_MAIN();
