#include "samfov/core/yaml_util.hpp"

#include <cmath>
#include <fstream>
#include <map>

#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"
#include "samfov/core/rotation.hpp"

namespace samfov::yaml {
namespace {

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// yaml-cpp keeps both entries of a repeated key and node[key] returns the first, so a duplicate
// would silently lose the later value: refuse it, anywhere in the document.
void refuseDuplicateKeys(const YAML::Node& node, const std::string& file, const std::string& path,
                         int depth = 0) {
  if (depth > 200) throw Error(file + (path.empty() ? "" : ": " + path), "nested too deeply");
  if (node.IsMap()) {
    std::map<std::string, int> first_line;
    for (const auto& entry : node) {
      if (!entry.first.IsScalar()) {
        throw Error(file + ": line " + std::to_string(entry.first.Mark().line + 1),
                    (path.empty() ? "" : path + ": ") + "expected a plain key (a string)");
      }
      const std::string key = entry.first.Scalar();
      const int line = entry.first.Mark().line + 1;
      const auto [it, inserted] = first_line.emplace(key, line);
      if (!inserted) {
        throw Error(file + ": " + join(path, key), "duplicate key (line " + std::to_string(line) +
                                                       ", first at line " +
                                                       std::to_string(it->second) + ")");
      }
      refuseDuplicateKeys(entry.second, file, join(path, key), depth + 1);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      refuseDuplicateKeys(node[i], file, path + "[" + std::to_string(i) + "]", depth + 1);
    }
  }
}

Node parse(std::istream* in, const std::string* text, const std::string& name) {
  YAML::Node root;
  try {
    root = in != nullptr ? YAML::Load(*in) : YAML::Load(*text);
  } catch (const YAML::Exception& e) {
    throw Error(name,
                "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  refuseDuplicateKeys(root, name, "");
  return {root, name, ""};
}

}  // namespace

std::string Node::where() const { return path.empty() ? file : file + ": " + path; }

void Node::fail(const std::string& what) const { throw Error(where(), what); }

bool Node::has(const std::string& key) const {
  return node.IsMap() && node[key].IsDefined() && !node[key].IsNull();
}

Node Node::operator[](const std::string& key) const {
  if (!node.IsMap()) fail("expected a map with key '" + key + "'");
  const YAML::Node child = node[key];
  if (!child.IsDefined() || child.IsNull()) {
    throw Error(file + ": " + join(path, key), "missing required field");
  }
  return {child, file, join(path, key)};
}

Node Node::at(std::size_t index) const {
  if (!node.IsSequence()) fail("expected a list");
  if (index >= node.size()) fail("index " + std::to_string(index) + " out of range");
  return {node[index], file, path + "[" + std::to_string(index) + "]"};
}

std::size_t Node::size() const { return node.IsSequence() || node.IsMap() ? node.size() : 0; }
bool Node::isMap() const { return node.IsMap(); }
bool Node::isSequence() const { return node.IsSequence(); }

double Node::asDouble() const {
  double value = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, value)) fail("expected a number");
  if (!std::isfinite(value)) fail("expected a finite number");
  return value;
}

int Node::asInt() const {
  int value = 0;
  if (!node.IsScalar() || !YAML::convert<int>::decode(node, value)) fail("expected an integer");
  return value;
}

bool Node::asBool() const {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
    fail("expected true or false");
  }
  return value;
}

std::string Node::asString() const {
  if (!node.IsScalar()) fail("expected a string");
  return node.Scalar();
}

std::vector<double> Node::asDoubles(std::size_t expected_count) const {
  if (!node.IsSequence()) fail("expected a list of numbers");
  if (expected_count != 0 && node.size() != expected_count) {
    fail("expected " + std::to_string(expected_count) + " values, got " +
         std::to_string(node.size()));
  }
  std::vector<double> values;
  values.reserve(node.size());
  for (std::size_t i = 0; i < node.size(); ++i) values.push_back(at(i).asDouble());
  return values;
}

Eigen::Vector3d Node::asVector3() const {
  const std::vector<double> v = asDoubles(3);
  return {v[0], v[1], v[2]};
}

double Node::getDouble(const std::string& key, double fallback) const {
  return has(key) ? (*this)[key].asDouble() : fallback;
}
int Node::getInt(const std::string& key, int fallback) const {
  return has(key) ? (*this)[key].asInt() : fallback;
}
bool Node::getBool(const std::string& key, bool fallback) const {
  return has(key) ? (*this)[key].asBool() : fallback;
}
std::string Node::getString(const std::string& key, const std::string& fallback) const {
  return has(key) ? (*this)[key].asString() : fallback;
}

void Node::requireOnlyKeys(std::initializer_list<const char*> allowed) const {
  if (!node.IsMap()) fail("expected a map");
  for (const auto& entry : node) {
    if (!entry.first.IsScalar()) fail("expected a plain key (a string)");
    const std::string key = entry.first.Scalar();
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      throw Error(file + ": " + join(path, key), "unknown key (expected one of: " + list + ")");
    }
  }
}

Node loadFile(const std::string& file) {
  requireReadableFile(file, "YAML file");
  std::ifstream in(file);
  if (!in) throw Error(file, "cannot open file");
  return parse(&in, nullptr, file);
}

Node loadString(const std::string& text, const std::string& name) {
  return parse(nullptr, &text, name);
}

Eigen::Isometry3d asPoseXyzRpyDeg(const Node& node) {
  node.requireOnlyKeys({"xyz", "rpy_deg"});
  const Eigen::Vector3d xyz = node["xyz"].asVector3();
  const Eigen::Vector3d rpy = node.has("rpy_deg")
                                  ? Eigen::Vector3d(node["rpy_deg"].asVector3() * (M_PI / 180.0))
                                  : Eigen::Vector3d::Zero();
  return makePose(rotationFromRpy(rpy.x(), rpy.y(), rpy.z()), xyz);
}

}  // namespace samfov::yaml
