#pragma once
/// @file
/// log.csv of a closed-loop run: one row per `decimation` control steps; the header names every
/// column with its unit, e.g. `t [s],q0 [rad],...` (datasets/scenarios/README.md lists them).

#include <fstream>
#include <string>
#include <vector>

#include "samfov/mission/step_sample.hpp"

namespace samfov::mission {

class RunLogWriter {
 public:
  /// Opens `path` and writes the header; throws samfov::Error if the file cannot be written.
  RunLogWriter(const std::string& path, int decimation);
  /// Writes a row for every `decimation`-th call (the first call always writes).
  void add(const StepSample& sample);
  /// Flushes and closes; throws samfov::Error on a write failure.
  void close();
  int rowsWritten() const { return rows_; }

  /// The header columns, with units, in file order.
  static std::vector<std::string> columns();

 private:
  std::string path_;
  std::ofstream out_;
  int decimation_;
  long calls_ = 0;
  int rows_ = 0;
};

}  // namespace samfov::mission
