#pragma once
/// @file
/// Runs build/bin/samfov from a test and captures its exit code, stdout and stderr.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace samfov::testing {

struct CliOutcome {
  int exit_code = -1;  // -1: killed by a signal (a crash)
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// `samfov <args>` with its output captured in files of `scratch` (a folder).
inline CliOutcome runSamfov(const std::string& args, const std::filesystem::path& scratch) {
  const std::string command = std::string(SAMFOV_BINARY_DIR) + "/bin/samfov " + args + " > " +
                              (scratch / "out.txt").string() + " 2> " +
                              (scratch / "err.txt").string();
  const int status = std::system(command.c_str());
  CliOutcome o;
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.out = slurp(scratch / "out.txt");
  o.err = slurp(scratch / "err.txt");
  return o;
}

}  // namespace samfov::testing
