#pragma once
/// @file
/// A file named in a scenario or mission YAML, relative to that YAML's folder.

#include <string>

#include "samfov/core/yaml_util.hpp"

namespace samfov::mission {

/// node[key] as a path (relative paths from the folder of node.file), which must be an existing,
/// readable regular file; else node[key].fail(...) with the reason. Never a std::filesystem
/// exception (a name too long for the file system is a reason too).
std::string existingFilePath(const yaml::Node& node, const char* key);

}  // namespace samfov::mission
