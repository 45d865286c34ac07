#pragma once
/// @file
/// Helpers shared by the fuzz targets: the expected-rejection guard and a scratch folder for the
/// readers that take a path.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "samfov/core/error.hpp"

namespace samfov::fuzz {

inline std::string asString(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Runs `f`; samfov::Error is the documented rejection of a bad input. Anything else escapes,
/// and libFuzzer (or the replay) reports it as a crash. SAMFOV_FUZZ_VERBOSE=1 prints the
/// rejections (to check that the seeds are accepted).
template <class F>
int guarded(F&& f) {
  static const bool verbose = std::getenv("SAMFOV_FUZZ_VERBOSE") != nullptr;
  try {
    f();
    if (verbose) std::cerr << "accepted\n";
  } catch (const samfov::Error& e) {
    if (verbose) std::cerr << "rejected: " << e.what() << "\n";
  }
  return 0;
}

/// A private folder under $TMPDIR, made once per process and removed at exit.
class ScratchDir {
 public:
  static const std::filesystem::path& path() {
    static ScratchDir dir;
    return dir.path_;
  }
  /// Writes `text` to <scratch>/<name> (creating sub-folders) and returns the full path.
  static std::string write(const std::string& name, const std::string& text) {
    const std::filesystem::path p = path() / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
    return p.string();
  }

 private:
  ScratchDir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/samfov-fuzz-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) std::abort();
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::filesystem::path path_;
};

}  // namespace samfov::fuzz
