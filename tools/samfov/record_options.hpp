#pragma once
/// @file
/// The `--record` options that `samfov run` and `samfov sim` share (mission/loop_recorder.hpp,
/// datasets/README.md). Included by the cmd_*.cpp files only (it brings CLI11 in).

#include <CLI/CLI.hpp>

#include <string>

#include "option_checks.hpp"
#include "samfov/mission/loop_recorder.hpp"

namespace samfov::cli {

/// Adds --record DIR, --record-every N, --record-joints-every N and --record-png-level L to
/// `sub`, parsed into `spec`; `what` is --record's help text.
inline void addRecordOptions(CLI::App* sub, mission::RecordSpec* spec, const std::string& what) {
  sub->add_option("--record", spec->dir, what);
  sub->add_option("--record-every", spec->image_every,
                  "record every N-th camera exposure of both cameras (default 1: every one)")
      ->check(numberIn(1, 1000000));
  sub->add_option("--record-joints-every", spec->joint_every,
                  "one joints/ row every N control periods (default 1: 1 kHz)")
      ->check(numberIn(1, 1000000));
  sub->add_option("--record-png-level", spec->png_compression,
                  "PNG compression of the recorded images, 0..9 (default 1; 9 is ~6 % smaller "
                  "on noisy images and ~5x slower)")
      ->check(numberIn(0, 9));
}

}  // namespace samfov::cli
