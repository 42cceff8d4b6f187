// Simulator::run's loops: one episode of any Controller through its virtual update, the whole
// run (engine/run_episodes.hpp), one function per case, each compiled once per instruction set
// (QUADFORCE_LANE_CLONES). A kind whose law the engine compiles runs through its CompiledLaw
// instead (engine/compiled_law_of.hpp).
#include <span>

#include "quadforce/engine/run_episodes.hpp"
#include "quadforce/lanes/lanes4.hpp"

namespace quadforce {

// Cloned too: AVX's three-operand encoding saves register copies, 17 % of a lone step's
// instructions (callgrind: 1724 to 1437). Without FMA its bits are the baseline copy's.
template <class Sensors, bool kLag, bool kPlain, bool kCeiling>
QUADFORCE_LANE_CLONES void Simulator::run_alone(const Simulator& simulation, Controller& controller,
                                                SampleSink* sink, BatchRunResult& result) {
  const Simulator* const simulations[1] = {&simulation};
  engine::VirtualController control(controller, simulation.plant_.mixer());
  engine::run_episodes<engine::RunLoop<Sensors, double, kLag, kPlain, kCeiling>>(
      simulations, control, sink, std::span<BatchRunResult>(&result, 1));
}

void Simulator::run_one(const Simulator& simulation, Controller& controller, SampleSink* sink,
                        BatchRunResult& result) {
  engine::with_lone_loop(simulation, sink, [&]<class Sensors, bool kLag, bool kPlain, bool kCeiling>() {
    run_alone<Sensors, kLag, kPlain, kCeiling>(simulation, controller, sink, result);
  });
}

}  // namespace quadforce
