#pragma once
/// @file
/// The one check of the CLI's numeric options. Every numeric option of every subcommand gets one
/// of these, so its valid range is in --help ("FLOAT:in (0, 100]") and a value outside it (NaN and
/// infinity included, which CLI::Range and CLI::PositiveNumber let through) is a parse error that
/// names the option: `samfov calib hand-eye: error: --pixel-sigma: -1 is not in (0, 100]`, exit 1.
/// Included by the cmd_*.cpp files only (it brings CLI11 in).

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace samfov::cli {

namespace detail {

inline std::string formatBound(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

inline CLI::Validator finiteNumberCheck(double lo, double hi, bool lo_open) {
  const std::string range =
      std::string(lo_open ? "(" : "[") + formatBound(lo) + ", " + formatBound(hi) + "]";
  return CLI::Validator(
      [lo, hi, lo_open, range](std::string& input) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(input.c_str(), &end);
        if (input.empty() || end != input.c_str() + input.size()) {
          return "'" + input + "' is not a number (expected one in " + range + ")";
        }
        if (!std::isfinite(value)) {
          return "'" + input + "' is not finite (expected a number in " + range + ")";
        }
        if ((lo_open ? !(value > lo) : !(value >= lo)) || !(value <= hi)) {
          return input + " is not in " + range;
        }
        return std::string();
      },
      "in " + range);
}

}  // namespace detail

/// A finite number in [lo, hi].
inline CLI::Validator numberIn(double lo, double hi) {
  return detail::finiteNumberCheck(lo, hi, false);
}

/// A finite number in (lo, hi], e.g. positiveUpTo(100) for a scale that must be > 0.
inline CLI::Validator positiveUpTo(double hi) { return detail::finiteNumberCheck(0.0, hi, true); }

}  // namespace samfov::cli
