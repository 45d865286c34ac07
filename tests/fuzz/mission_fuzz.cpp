// Mission YAML -> parseMission, named as a file of datasets/missions/ so that the seeds'
// relative paths (scene, URDF, cameras) reach the shipped files.
#include "fuzz_util.hpp"
#include "samfov/core/yaml_util.hpp"
#include "samfov/mission/mission_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string name = std::string(SAMFOV_SOURCE_DIR) + "/datasets/missions/fuzz.yaml";
  return samfov::fuzz::guarded([&] {
    samfov::mission::MissionSpec m = samfov::mission::parseMission(
        samfov::yaml::loadString(samfov::fuzz::asString(data, size), name));
    samfov::mission::applySeed(m, 7);
  });
}
