#pragma once
/// @file
/// Strict YAML reading. Every error names the file and the dotted field path, and says what was
/// expected; unknown keys are errors (docs/architecture.md, Files).

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace samfov::yaml {

/// A YAML node with the file and the path it came from, for error messages.
struct Node {
  YAML::Node node;
  std::string file;
  std::string path;  // dotted, e.g. "box.tags[1].size_m"; empty at the root

  bool has(const std::string& key) const;
  Node operator[](const std::string& key) const;  // throws if missing
  Node at(std::size_t index) const;                // throws if out of range
  std::size_t size() const;
  bool isMap() const;
  bool isSequence() const;

  double asDouble() const;  // throws unless a finite number
  int asInt() const;
  bool asBool() const;
  std::string asString() const;
  std::vector<double> asDoubles(std::size_t expected_count = 0) const;  // 0: any count
  Eigen::Vector3d asVector3() const;

  double getDouble(const std::string& key, double fallback) const;
  int getInt(const std::string& key, int fallback) const;
  bool getBool(const std::string& key, bool fallback) const;
  std::string getString(const std::string& key, const std::string& fallback) const;

  /// Throws samfov::Error naming the first key of this map that is not in `allowed`.
  void requireOnlyKeys(std::initializer_list<const char*> allowed) const;
  /// "<file>: <path>: <what>"
  [[noreturn]] void fail(const std::string& what) const;
  std::string where() const;
};

/// Loads a YAML file; a missing file or a syntax error throws samfov::Error naming the file.
Node loadFile(const std::string& file);
/// Parses YAML text (for tests and inline strings); `name` stands in for the file name.
Node loadString(const std::string& text, const std::string& name);

/// A pose written as `{xyz: [x, y, z], rpy_deg: [r, p, y]}` (URDF's fixed-axis roll-pitch-yaw).
Eigen::Isometry3d asPoseXyzRpyDeg(const Node& node);

}  // namespace samfov::yaml
