// Calibration target YAML (calib/targets/) -> parseCalibrationTarget, then its points.
#include "fuzz_util.hpp"
#include "samfov/calibration/calibration_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return samfov::fuzz::guarded([&] {
    const samfov::CalibrationTarget t =
        samfov::parseCalibrationTarget(samfov::fuzz::asString(data, size), "target.yaml");
    t.describe();
    t.points();
  });
}
