#pragma once
/// @file
/// The one check every reader makes before it opens an input file (docs/architecture.md, Files):
/// the path exists, names a regular file (not a directory, a socket or a device) and can be read.
/// A reader that gets a directory or a YAML map where a file belongs fails here with one line,
/// instead of in its parser.

#include <string>

namespace samfov {

/// Why `path` cannot be read as a file, e.g. "no such file", "is a directory, expected a file";
/// empty when it is an existing, readable regular file. Never throws.
std::string unreadableFileReason(const std::string& path);

/// Throws samfov::Error "<path>: cannot open <what>: <reason>" unless `path` is an existing,
/// readable regular file. `what` names the file's role, e.g. "URDF file", "image file".
void requireReadableFile(const std::string& path, const std::string& what);

/// Whether `path` is an existing directory. Never throws: a name too long, a permission denied or
/// a loop of links is "no" (std::filesystem::is_directory without an error_code throws there).
bool isDirectory(const std::string& path);

}  // namespace samfov
