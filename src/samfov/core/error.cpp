#include "samfov/core/error.hpp"

namespace samfov {

Error::Error(const std::string& message) : std::runtime_error(message) {}
Error::Error(const std::string& where, const std::string& what)
    : std::runtime_error(where + ": " + what) {}

}  // namespace samfov
