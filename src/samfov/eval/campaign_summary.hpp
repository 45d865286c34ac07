#pragma once
/// @file
/// Per-sequence and campaign figures of evaluated sequences, and the files that carry them:
/// OUT/summary.json and OUT/report.md. They are computed from sequences as readSequence()
/// returns them, so one unsharded run and the merge of its shards give the same files
/// (identical but for the measured timings, which sit in their own "timing" sections).

#include <string>
#include <vector>

#include "samfov/eval/sequence_evaluator.hpp"

namespace samfov::eval {

/// Order statistics of the finite values of a sample (n = 0: the others are NaN).
struct Stats {
  int n = 0;
  double median = kNaN, p95 = kNaN, max = kNaN;
};
/// Median and 95th percentile by linear interpolation between order statistics (numpy's default).
Stats statsOf(std::vector<double> values);

/// Writes OUT/summary.json and OUT/report.md for `sequences` (sorted by name here), with
/// `plots` (file names in OUT) listed in the report. Throws samfov::Error naming the file on an
/// I/O error.
void writeCampaign(const std::string& out_dir, std::vector<SequenceResult> sequences,
                   const std::vector<std::string>& plots = {});

}  // namespace samfov::eval
