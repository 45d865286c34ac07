#pragma once
// A fresh, empty folder per test process for the calibration tests' files.
#include <unistd.h>

#include <filesystem>
#include <string>

namespace samfov::test {

inline std::string tempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("samfov_calib_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace samfov::test
