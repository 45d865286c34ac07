// Scene YAML (models/scene.yaml's format) -> loadScene, which reads from a path.
#include "fuzz_util.hpp"
#include "samfov/model/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return samfov::fuzz::guarded([&] {
    const std::string path =
        samfov::fuzz::ScratchDir::write("scene.yaml", samfov::fuzz::asString(data, size));
    const samfov::Scene scene = samfov::loadScene(path);
    for (const samfov::TagMarker& tag : scene.tags) samfov::tagCornersInBox(tag);
  });
}
