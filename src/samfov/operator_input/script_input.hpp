#pragma once
/// @file
/// A scripted operator: a CSV of timed input rows, for tests, demos and recorded sessions. It
/// drives the teleop loop exactly as a device would, so a script can rehearse every path the
/// loop has (deadman release, stale input, device removal) deterministically.
///
/// Format (datasets/teleop/README.md, "Input devices"):
///   t [s],deadman,left_y        <- header: `t [s]` or `t` first, then any subset of kAxisNames
///   0.0,1,0                        and kButtonNames (a missing column reads 0 / released)
///   0.5,1,0.8                   <- rows: strictly increasing t >= 0; sticks in [-1, 1],
///   2.0,0,0                        triggers in [0, 1], buttons 0 or 1
/// Blank lines and lines whose first non-blank character is '#' are skipped.

#include <cstddef>
#include <string>
#include <vector>

#include "samfov/operator_input/operator_input.hpp"

namespace samfov::teleop {

/// One row of a script: the input from t_s on.
struct ScriptRow {
  double t_s = 0.0;
  OperatorInput input;
};

/// Limits of loadInputScript, so that a wrong file (a video, /dev/zero) fails with a message
/// instead of filling the memory.
constexpr std::size_t kMaxScriptRows = 1'000'000;
constexpr std::size_t kMaxScriptLineBytes = 64 * 1024;

/// Replays a script with a zero-order hold. read(t) returns the last row with t_row <= t and
/// last_event_s = t_row: every row is one event, so a gap between rows longer than the loop's
/// input timeout reads as a stale input (to hold a value, repeat the row). Before the first
/// row and after the last row's time plus end_hold_s, the script is not connected: the script
/// ending is how the loop sees a device removed.
class ScriptInput : public InputSource {
 public:
  /// `rows` as loadInputScript checks them (non-empty, times finite, >= 0, strictly
  /// increasing); throws samfov::Error naming `name` otherwise. end_hold_s >= 0 (s) keeps the
  /// last row connected that long after its time.
  ScriptInput(std::string name, std::vector<ScriptRow> rows, double end_hold_s = 0.0);

  InputReading read(double t_s) override;
  /// "script <name>".
  std::string describe() const override;

  const std::vector<ScriptRow>& rows() const { return rows_; }
  /// Loop time (s) after which read() reports not connected.
  double endTime() const { return rows_.back().t_s + end_hold_s_; }

 private:
  std::string name_;
  std::vector<ScriptRow> rows_;
  double end_hold_s_;
};

/// Reads a script file (format above). Throws samfov::Error "<path>:<line>: column <n> '<name>':
/// expected ..., got '...'" for the first problem: an unknown, duplicate or empty column name,
/// a row with too few or too many cells, a time that is not finite, negative or not strictly
/// increasing, an axis outside its range, a button other than 0/1, anything that is not a
/// number; also a missing header, no rows, a line over kMaxScriptLineBytes or more than
/// kMaxScriptRows rows.
ScriptInput loadInputScript(const std::string& path, double end_hold_s = 0.0);

}  // namespace samfov::teleop
