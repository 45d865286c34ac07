// Replays fuzz inputs without libFuzzer (the normal GCC build, ctest): every file of the folders
// (or files) given on the command line goes once through LLVMFuzzerTestOneInput. A crash, a
// sanitizer report or an exception other than samfov::Error fails the test, naming the file.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg = argv[i];
    if (fs::is_directory(arg)) {
      for (const fs::directory_entry& e : fs::recursive_directory_iterator(arg)) {
        if (e.is_regular_file() && e.path().filename() != ".gitkeep") inputs.push_back(e.path());
      }
    } else if (fs::is_regular_file(arg)) {
      inputs.push_back(arg);
    }  // a missing folder (no regressions yet) is no input
  }
  std::sort(inputs.begin(), inputs.end());  // a stable order for a reproducible log
  double slowest_s = 0.0;
  std::string slowest;
  for (const fs::path& p : inputs) {
    std::ifstream in(p, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    std::cout << "replay " << p.string() << " (" << bytes.size() << " bytes)" << std::endl;
    const auto t0 = std::chrono::steady_clock::now();
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s > slowest_s) {
      slowest_s = s;
      slowest = p.string();
    }
  }
  std::cout << inputs.size() << " inputs replayed";
  if (!slowest.empty()) std::cout << "; slowest " << slowest_s << " s (" << slowest << ")";
  std::cout << std::endl;
  // libFuzzer's hang limit (tools/fuzz.sh) is 1 s per input; a replay this slow is a hang too.
  if (slowest_s > 5.0) {
    std::cerr << "hang: " << slowest << " took " << slowest_s << " s" << std::endl;
    return 1;
  }
  return inputs.empty() ? 1 : 0;  // an empty corpus means the paths are wrong
}
