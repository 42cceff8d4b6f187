// The loops of every run, each compiled once per instruction set (QUADFORCE_LANE_CLONES):
// Simulator::run_batch's up to four episodes of the paper's controller in SIMD lanes, and
// Simulator::run's one episode, with the paper's law inline or any controller through its
// virtual update. The loop itself is the tick pipeline, sim/tick_pipeline.hpp.
#include <array>
#include <span>

#include "quadforce/lanes/lanes4.hpp"
#include "quadforce/sim/tick_pipeline.hpp"

namespace quadforce {

template <class Sensors, bool kLag, bool kCeiling>
QUADFORCE_LANE_CLONES void Simulator::run_lanes(std::span<const Simulator* const> simulations,
                                                std::span<const PaperController* const> controllers,
                                                std::span<BatchRunResult> results) {
  std::array<const PaperController*, kLaneCount> law_of;
  for (std::size_t lane = 0; lane < kLaneCount; ++lane) {
    law_of[lane] = controllers[lane < controllers.size() ? lane : 0];
  }
  pipeline::InlinePaperLaw<Lanes4> control(law_of);
  run_loop<Sensors, Lanes4, kLag, true, kCeiling>(simulations, control, nullptr, results);
}

// Cloned too: AVX's three-operand encoding saves register copies, 17 % of a lone step's
// instructions (callgrind: 1724 to 1437). Without FMA its bits are the baseline copy's.
template <class Sensors, bool kLag, bool kPlain, bool kCeiling, bool kInlineLaw>
QUADFORCE_LANE_CLONES void Simulator::run_alone(const Simulator& simulation, Controller& controller,
                                                SampleSink* sink, BatchRunResult& result) {
  const Simulator* const simulations[1] = {&simulation};
  const std::span<BatchRunResult> results(&result, 1);
  if constexpr (kInlineLaw) {
    pipeline::InlinePaperLaw<double> control({static_cast<const PaperController*>(&controller)});
    run_loop<Sensors, double, kLag, kPlain, kCeiling>(simulations, control, sink, results);
  } else {
    pipeline::VirtualController control(controller, simulation.plant_.mixer());
    run_loop<Sensors, double, kLag, kPlain, kCeiling>(simulations, control, sink, results);
  }
}

void Simulator::run_batch_lanes(std::span<const Simulator* const> simulations,
                                std::span<const PaperController* const> controllers,
                                std::span<BatchRunResult> results) {
  bool ceilings = true;  // every lane's surface a ceiling: the loop compiles that branch alone
  for (const Simulator* s : simulations) ceilings = ceilings && s->plant_.ceiling();
  with_sensor_model(simulations[0]->scenario_.sensors.model, [&]<class Sensors>() {
    const auto run = [&]<bool kLag>() {
      if (ceilings) {
        run_lanes<Sensors, kLag, true>(simulations, controllers, results);
      } else {
        run_lanes<Sensors, kLag, false>(simulations, controllers, results);
      }
    };
    if (simulations[0]->plant_.has_lag()) {
      run.template operator()<true>();
    } else {
      run.template operator()<false>();
    }
  });
}

void Simulator::run_one(const Simulator& simulation, Controller& controller, SampleSink* sink,
                        BatchRunResult& result) {
  const bool plain = sink == nullptr && simulation.plant_.tool_at_cg();
  const bool inline_law = dynamic_cast<PaperController*>(&controller) != nullptr;
  with_sensor_model(simulation.scenario_.sensors.model, [&]<class Sensors>() {
    const bool ceiling = simulation.plant_.ceiling();
    const auto run = [&]<bool kLag>() {
      if (plain && ceiling && inline_law) {
        run_alone<Sensors, kLag, true, true, true>(simulation, controller, sink, result);
      } else if (plain && ceiling) {
        run_alone<Sensors, kLag, true, true, false>(simulation, controller, sink, result);
      } else if (plain && inline_law) {
        run_alone<Sensors, kLag, true, false, true>(simulation, controller, sink, result);
      } else if (plain) {
        run_alone<Sensors, kLag, true, false, false>(simulation, controller, sink, result);
      } else if (inline_law) {
        run_alone<Sensors, kLag, false, false, true>(simulation, controller, sink, result);
      } else {
        run_alone<Sensors, kLag, false, false, false>(simulation, controller, sink, result);
      }
    };
    if (simulation.plant_.has_lag()) {
      run.template operator()<true>();
    } else {
      run.template operator()<false>();
    }
  });
}

}  // namespace quadforce
