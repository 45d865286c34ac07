// OpenCV FileStorage camera file (calib/cam0.yaml's format) -> loadCameraCalibration, which
// reads from a path; whatever loads is written back and read again.
#include "fuzz_util.hpp"
#include "samfov/perception/camera_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return samfov::fuzz::guarded([&] {
    const std::string path =
        samfov::fuzz::ScratchDir::write("camera.yaml", samfov::fuzz::asString(data, size));
    const samfov::CameraModel cam = samfov::loadCameraCalibration(path);
    const std::string copy = (samfov::fuzz::ScratchDir::path() / "camera_copy.yaml").string();
    samfov::saveCameraCalibration(copy, cam);
    samfov::loadCameraCalibration(copy);
  });
}
