// `samfov fov --targets`: the first JSON line of a `samfov detect --json` file ->
// targetsFromDetectJson. That parser is file-local to cmd_fov.cpp, so the file is included here
// whole; its subcommand registers into the registry defined below and is never run.
#include "cmd_fov.cpp"  // NOLINT(bugprone-suspicious-include)
#include "fuzz_util.hpp"

namespace samfov::cli {
std::vector<CommandEntry>& commandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}
}  // namespace samfov::cli

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const samfov::Scene layout =
      samfov::loadScene(std::string(SAMFOV_SOURCE_DIR) + "/models/scene.yaml");
  return samfov::fuzz::guarded([&] {
    const std::string path =
        samfov::fuzz::ScratchDir::write("targets.jsonl", samfov::fuzz::asString(data, size));
    samfov::cli::targetsFromDetectJson(path, layout);
  });
}
