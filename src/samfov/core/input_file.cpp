#include "samfov/core/input_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "samfov/core/error.hpp"

namespace samfov {

std::string unreadableFileReason(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty()) return "empty path";
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {
    return ec && ec != std::errc::no_such_file_or_directory ? ec.message() : "no such file";
  }
  if (fs::is_directory(status)) return "is a directory, expected a file";
  if (!fs::is_regular_file(status)) return "not a regular file";
  if (::access(path.c_str(), R_OK) != 0) return std::strerror(errno);
  return "";
}

bool isDirectory(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec) && !ec;
}

void requireReadableFile(const std::string& path, const std::string& what) {
  const std::string reason = unreadableFileReason(path);
  if (!reason.empty())
    throw Error(path.empty() ? what : path, "cannot open " + what + ": " + reason);
}

}  // namespace samfov
