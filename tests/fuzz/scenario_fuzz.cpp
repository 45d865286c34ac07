// Scenario YAML -> parseScenario, named as a file of datasets/scenarios/ so that the seeds'
// relative paths reach the shipped files (the parser checks paths; it reads none).
#include "fuzz_util.hpp"
#include "samfov/core/yaml_util.hpp"
#include "samfov/mission/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string name = std::string(SAMFOV_SOURCE_DIR) + "/datasets/scenarios/fuzz.yaml";
  return samfov::fuzz::guarded([&] {
    samfov::mission::parseScenario(
        samfov::yaml::loadString(samfov::fuzz::asString(data, size), name));
  });
}
