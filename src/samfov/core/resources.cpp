#include "samfov/core/resources.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <vector>

#include "samfov/core/error.hpp"

namespace samfov {
namespace {

namespace fs = std::filesystem;

bool holdsModels(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "models", ec);
}

// The running program's path (Linux), empty if unknown.
fs::path programPath() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe;
}

bool isInside(const fs::path& file, const fs::path& dir) {
  const fs::path f = file.lexically_normal();
  const fs::path d = dir.lexically_normal();
  auto fi = f.begin();
  for (auto di = d.begin(); di != d.end(); ++di, ++fi) {
    if (di->empty()) continue;  // a trailing separator
    if (fi == f.end() || *fi != *di) return false;
  }
  return true;
}

// "a/./b/" -> "a/b", so that dataPath() never joins with "//".
std::string tidy(const fs::path& dir) {
  std::string s = dir.lexically_normal().string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

}  // namespace

std::string dataDir() {
  if (const char* env = std::getenv("SAMFOV_DATA_DIR"); env != nullptr && *env != '\0') {
    if (!holdsModels(env)) {
      throw Error("SAMFOV_DATA_DIR", std::string("'") + env +
                                         "' has no models/ folder (expected samfov's data "
                                         "folder, e.g. <prefix>/share/samfov)");
    }
    return tidy(env);
  }
  const fs::path source = SAMFOV_SOURCE_DATA_DIR;
  const fs::path exe = programPath();
  std::vector<fs::path> candidates;
  if (!exe.empty()) candidates.push_back(exe.parent_path().parent_path() / "share" / "samfov");
  if (!exe.empty() && isInside(exe, SAMFOV_BINARY_DIR)) candidates.push_back(source);
  candidates.push_back(SAMFOV_INSTALL_DATA_DIR);
  candidates.push_back(source);
  std::string searched;
  for (const fs::path& dir : candidates) {
    if (holdsModels(dir)) return tidy(dir);
    searched += (searched.empty() ? "" : ", ") + dir.string();
  }
  throw Error("samfov data folder", "not found (looked in " + searched +
                                        "); set SAMFOV_DATA_DIR to <prefix>/share/samfov");
}

std::string dataPath(const std::string& relative) { return dataDir() + "/" + relative; }

}  // namespace samfov
