#include "samfov/eval/shard.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "samfov/core/error.hpp"

namespace samfov::eval {

Shard parseShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  const auto parse = [&](const std::string& s, int* v) {
    if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), ::isdigit)) return false;
    *v = std::atoi(s.c_str());
    return true;
  };
  Shard shard;
  if (slash == std::string::npos || !parse(text.substr(0, slash), &shard.index) ||
      !parse(text.substr(slash + 1), &shard.count) || shard.count < 1 || shard.index < 1 ||
      shard.index > shard.count)
    throw Error("--shard", "expected I/N with 1 <= I <= N (e.g. 2/8), got '" + text + "'");
  return shard;
}

std::vector<std::size_t> shardSelection(std::size_t count, const Shard& shard) {
  std::vector<std::size_t> out;
  for (std::size_t i = static_cast<std::size_t>(shard.index - 1); i < count;
       i += static_cast<std::size_t>(shard.count))
    out.push_back(i);
  return out;
}

std::vector<std::string> sortedDatasets(const std::vector<std::string>& paths) {
  std::vector<std::string> out;
  for (const std::string& p : paths) {
    std::string s = std::filesystem::path(p).lexically_normal().string();
    while (s.size() > 1 && s.back() == '/') s.pop_back();
    out.push_back(s);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<std::string> sequenceNames(const std::vector<std::string>& sorted) {
  std::vector<std::string> names;
  std::map<std::string, int> uses;
  for (const std::string& p : sorted) {
    std::string name = std::filesystem::path(p).filename().string();
    if (name.empty() || name == "." || name == "..")
      name = std::filesystem::absolute(p).lexically_normal().filename().string();
    if (name.empty()) name = "sequence";
    names.push_back(name);
    ++uses[name];
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    if (uses[names[i]] > 1) names[i] += "-" + std::to_string(i + 1);
  return names;
}

}  // namespace samfov::eval
