#pragma once
// Helpers of the dataset tests: a fresh folder per test, and a small known image.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace samfov::test {

inline std::string datasetTempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("samfov_dataset_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// A w x h grey ramp that differs per `seed`, so that images are told apart.
inline std::vector<std::uint8_t> rampImage(int w, int h, int seed) {
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(w) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      pixels[static_cast<std::size_t>(v) * w + u] =
          static_cast<std::uint8_t>((u * 3 + v * 7 + seed * 31) & 0xFF);
  return pixels;
}

inline void writeText(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path) << text;
}

}  // namespace samfov::test
