#pragma once
/// @file
/// Splitting a campaign's sequences over the jobs of a cluster: shard I of N takes every N-th
/// sequence of the sorted list, starting at the I-th, so the N shards partition the list
/// whatever the machine, and `samfov eval merge` of their outputs equals one unsharded run.

#include <cstddef>
#include <string>
#include <vector>

namespace samfov::eval {

struct Shard {
  int index = 1;  // 1-based
  int count = 1;
};

/// "I/N" with 1 <= I <= N; throws samfov::Error naming the option and what was expected.
Shard parseShard(const std::string& text);

/// The positions in `sorted` (the campaign's sequences, sorted) that shard `shard` evaluates.
std::vector<std::size_t> shardSelection(std::size_t count, const Shard& shard);

/// Sorted, normalised dataset paths (duplicates removed).
std::vector<std::string> sortedDatasets(const std::vector<std::string>& paths);

/// A unique output name per dataset of the sorted list: its folder name, with "-<k>" (its
/// position) appended where two datasets share a folder name. Every shard sees the same names.
std::vector<std::string> sequenceNames(const std::vector<std::string>& sorted);

}  // namespace samfov::eval
