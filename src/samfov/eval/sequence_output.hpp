#pragma once
/// @file
/// A sequence's evaluation on disk, the unit that shards and merges move around:
///
///   OUT/sequences/<name>/frames.csv      one row per evaluated camera frame (FrameRow)
///   OUT/sequences/<name>/tags.csv        one row per tag detection (id, margin, corners)
///   OUT/sequences/<name>/features.csv    one row per target feature per frame (occlusion)
///   OUT/sequences/<name>/sequence.json   name, source folder, counts, every skipped item
///
/// Numbers are written with 9 significant digits, so that reading a sequence back and summing
/// it up gives the same campaign figures whether it was evaluated here or in another shard.

#include <string>
#include <vector>

#include "samfov/eval/sequence_evaluator.hpp"

namespace samfov::eval {

/// The columns of frames.csv, in order.
const std::vector<std::string>& frameColumns();

/// Writes `result` into `dir` (created). Throws samfov::Error naming the file on an I/O error.
void writeSequence(const std::string& dir, const SequenceResult& result);

/// What the campaign figures need of a sequence, read back from writeSequence's files: the
/// frame rows without tags and feature pixels (counts and flags are kept). Throws
/// samfov::Error naming the file and the field on a malformed file.
SequenceResult readSequence(const std::string& dir);

}  // namespace samfov::eval
