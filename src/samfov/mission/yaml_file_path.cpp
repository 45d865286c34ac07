#include "samfov/mission/yaml_file_path.hpp"

#include <filesystem>

#include "samfov/core/input_file.hpp"

namespace samfov::mission {

std::string existingFilePath(const yaml::Node& node, const char* key) {
  const std::filesystem::path value = node[key].asString();
  const std::filesystem::path base = std::filesystem::path(node.file).parent_path();
  const std::string path = (value.is_absolute() || base.empty() ? value : base / value).string();
  if (const std::string why = unreadableFileReason(path); !why.empty()) {
    node[key].fail("file '" + path + "' does not exist or is not a file (" + why + ")");
  }
  return path;
}

}  // namespace samfov::mission
