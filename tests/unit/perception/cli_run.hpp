#pragma once
// Test helper: runs the samfov binary of this build and collects its exit code, its stdout as
// JSON lines and its stderr (for the error message checks).
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace samfov::test {

struct CliRun {
  int exit_code = -1;
  std::vector<nlohmann::json> lines;
  std::string stderr_text;
};

/// Runs `samfov <args>`; `name` picks the file stderr is captured in (one per test binary).
inline CliRun runSamfov(const std::string& args, const std::string& name) {
  const std::string err_file = std::string(SAMFOV_BINARY_DIR) + "/tests/" + name + ".stderr";
  const std::string command =
      std::string(SAMFOV_BINARY_DIR) + "/bin/samfov " + args + " 2>" + err_file;
  CliRun out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  std::string text;
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) text += buffer;
  const int status = pclose(pipe);
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.lines.push_back(nlohmann::json::parse(line));
  }
  std::ifstream err(err_file);
  out.stderr_text.assign(std::istreambuf_iterator<char>(err), std::istreambuf_iterator<char>());
  return out;
}

}  // namespace samfov::test
