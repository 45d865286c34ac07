// Kalibr camchain.yaml -> loadKalibrCamchain, which reads from a path.
#include "fuzz_util.hpp"
#include "samfov/perception/camera_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return samfov::fuzz::guarded([&] {
    const std::string path =
        samfov::fuzz::ScratchDir::write("camchain.yaml", samfov::fuzz::asString(data, size));
    samfov::loadKalibrCamchain(path);
  });
}
