// Controller gains YAML (models/controller/default_gains.yaml's format) -> loadControllerGains.
#include "fuzz_util.hpp"
#include "samfov/control/controller_gains_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return samfov::fuzz::guarded([&] {
    const std::string path =
        samfov::fuzz::ScratchDir::write("gains.yaml", samfov::fuzz::asString(data, size));
    samfov::controllerGainsToYaml(samfov::loadControllerGains(path));
  });
}
