// sweep-merge: the shards of one sweep (run with --shard i/N) put back together into the
// results.csv and sweep.yaml the whole sweep would have written.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace quadforce::sweep {

/// The two files of one shard's output directory.
struct ShardOutput {
  std::string dir;  ///< for messages
  std::string sweep_yaml;
  std::string results_csv;
};

/// Reads DIR/sweep.yaml and DIR/results.csv (throws SweepError naming DIR, also when DIR holds
/// an unfinished sweep's journal).
ShardOutput read_shard_output(const std::string& dir);

/// Throws SweepError if the merge's output directory `out` is one of its input directories
/// (the same directory by filesystem identity, whatever the spelling or symlinks).
void check_merge_output(const std::string& out, const std::vector<std::string>& dirs);

struct MergedSweep {
  std::string results_csv;  ///< byte for byte what the unsharded sweep writes
  std::string sweep_yaml;   ///< the sweep with shard: null
  std::string name;         ///< the base scenario's name
  std::size_t runs = 0;
  std::size_t shards = 0;
};

/// Checks that the outputs are shards of one sweep (the same runs: see sweep_difference), each
/// complete and matching the CRC-32 its sweep.yaml records, with the indices 0 .. N-1 each once,
/// and merges them in run order. Throws SweepError (naming the directory) or io::ScenarioError.
MergedSweep merge_shards(const std::vector<ShardOutput>& shards);

}  // namespace quadforce::sweep
