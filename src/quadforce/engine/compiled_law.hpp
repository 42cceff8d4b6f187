// A controller kind whose law the engine compiles into its tick: such a kind runs in SIMD lanes
// (sweeps, tune, `bench --lanes 4`), runs alone with its law inline (no virtual call per
// update), and may drive a batch of episodes from force set-points (Python's VectorEnv,
// action="force_setpoint"). A kind declares it by registering a CompiledLaw beside its factory
// (kinds/controller_registry.hpp); the engine names no controller class. Every result of a
// compiled law equals, bit for bit, the run of the kind's factory-built Controller through its
// virtual update (tested).
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "quadforce/engine/simulator.hpp"

namespace quadforce {

class EpisodeBatch;
namespace engine {
class BatchEngine;
}

class CompiledLaw {
 public:
  virtual ~CompiledLaw() = default;

  /// The controller kind this law is the inline form of.
  virtual const std::string& kind() const = 0;

  /// Whether scenarios a and b (both of kind()) take the same branches of the law, so that
  /// their episodes can share lanes (the numbers may differ).
  virtual bool same_branches(const Scenario& a, const Scenario& b) const = 0;

  /// One run of `simulation` (its scenario of kind()) with the law inline; `sink` may be null.
  /// Throws std::invalid_argument when the scenario's parameters cannot make the law.
  virtual BatchRunResult simulate(const Simulator& simulation, SampleSink* sink) const = 0;

  /// 1 to kLaneCount runs at once in SIMD lanes, each result equal to simulate()'s. They must
  /// batch with the first (Simulator::batches_with and same_branches; std::invalid_argument
  /// otherwise).
  virtual std::vector<BatchRunResult> simulate_lanes(
      std::span<const Simulator* const> simulations) const = 0;

  /// Whether it takes a desired contact force f_d from outside in place of its schedule.
  virtual bool takes_force_setpoint() const = 0;

  /// EpisodeBatch's engine for force set-points (engine/batch_engine.hpp), when it takes them.
  virtual std::unique_ptr<engine::BatchEngine> force_setpoint_engine(EpisodeBatch& batch) const = 0;
};

}  // namespace quadforce
