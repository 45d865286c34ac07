// FoV config YAML (models/fov/default.yaml's format) -> fov::loadFovConfig.
#include "fuzz_util.hpp"
#include "samfov/fov/fov_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return samfov::fuzz::guarded([&] {
    const std::string path =
        samfov::fuzz::ScratchDir::write("fov.yaml", samfov::fuzz::asString(data, size));
    samfov::fov::loadFovConfig(path);
  });
}
