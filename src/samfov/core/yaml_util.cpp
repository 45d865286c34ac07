#include "samfov/core/yaml_util.hpp"

#include <cmath>
#include <fstream>

#include "samfov/core/error.hpp"
#include "samfov/core/rotation.hpp"

namespace samfov::yaml {
namespace {

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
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
    const std::string key = entry.first.as<std::string>();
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
  std::ifstream in(file);
  if (!in) throw Error(file, "cannot open file");
  try {
    return {YAML::Load(in), file, ""};
  } catch (const YAML::Exception& e) {
    throw Error(file, "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " +
                          e.msg);
  }
}

Node loadString(const std::string& text, const std::string& name) {
  try {
    return {YAML::Load(text), name, ""};
  } catch (const YAML::Exception& e) {
    throw Error(name, "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " +
                          e.msg);
  }
}

Eigen::Isometry3d asPoseXyzRpyDeg(const Node& node) {
  node.requireOnlyKeys({"xyz", "rpy_deg"});
  const Eigen::Vector3d xyz = node["xyz"].asVector3();
  const Eigen::Vector3d rpy =
      node.has("rpy_deg") ? Eigen::Vector3d(node["rpy_deg"].asVector3() * (M_PI / 180.0))
                          : Eigen::Vector3d::Zero();
  return makePose(rotationFromRpy(rpy.x(), rpy.y(), rpy.z()), xyz);
}

}  // namespace samfov::yaml
