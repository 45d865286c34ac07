#pragma once
/// @file
/// The one exception type samfov throws, at I/O boundaries only (files, CLI arguments).
/// Real-time code (model and control step functions) never throws; it returns a status.

#include <stdexcept>
#include <string>

namespace samfov {

/// An error at an I/O boundary. The message is one line that names the file (or argument),
/// the field, and what was expected, e.g. `models/sam.urdf: joint 'a2': missing <limit>`.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message);
  /// Builds "<where>: <what>".
  Error(const std::string& where, const std::string& what);
};

}  // namespace samfov
