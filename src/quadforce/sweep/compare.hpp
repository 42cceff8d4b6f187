// Are two sweep definitions the same sweep (the same runs, giving the same rows), whatever
// their spelling? sweep-merge asks it of the shards, --resume of the command and the journal.
#pragma once

#include <string>

#include "quadforce/sim/scenario.hpp"
#include "quadforce/sweep/sweep.hpp"

namespace quadforce::sweep {

enum class ShardMatch {
  kCount,         ///< shards of one sweep: the same count, any index (sweep-merge)
  kCountAndIndex  ///< the same shard, or both whole sweeps (--resume)
};

/// What makes `b` (whose base resolves to `b_base`) another sweep than `a`, as a message such
/// as "seed 8 instead of 7"; empty when they are the same sweep. Compared, in this order:
/// the params (key and values: `1,2` and `1.0,2.0` are the same), samples, seed, the shard,
/// the base scenario resolved (io::scenario_to_yaml; its first differing key is named), the
/// base text (the file's content, not its path: the same resolved base from another text may
/// give other runs, whose derived defaults such as output.dt follow a swept key) and the --set
/// overrides (key by key, their values as YAML: `0.01` and `0.010` are the same). The path of
/// the scenario file is not compared.
std::string sweep_difference(const SweepDefinition& a, const Scenario& a_base,
                             const SweepDefinition& b, const Scenario& b_base, ShardMatch shard);

}  // namespace quadforce::sweep
