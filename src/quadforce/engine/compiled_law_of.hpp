// A law as a CompiledLaw (engine/compiled_law.hpp): the engine's whole-run driver
// (engine/run_episodes.hpp) and batch engine (engine/batch_engine.hpp) instantiated with it,
// each loop once per instruction set. A kind's own file instantiates it (kinds/paper_kind.cpp)
// and compiles with the engine's flags (-Wno-psabi: Lanes4 values pass between its functions
// only). Private to the library.
//
// Law: what InlineLaw (engine/advance.hpp) asks, plus
//   coefficients(scenario) -> Coefficients<double>   throws std::invalid_argument
//   structure(scenario) -> Structure                 (operator==: lanes share it)
//   kTakesForceSetpoint                              whether f_d may come from outside
#pragma once

#include <array>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "quadforce/engine/batch_engine.hpp"
#include "quadforce/engine/compiled_law.hpp"
#include "quadforce/engine/run_episodes.hpp"
#include "quadforce/lanes/lanes4.hpp"

namespace quadforce::engine {

template <class Law>
class CompiledLawOf final : public CompiledLaw {
 public:
  template <class T>
  using Coefficients = typename Law::template Coefficients<T>;

  explicit CompiledLawOf(std::string kind) : kind_(std::move(kind)) {}

  const std::string& kind() const override { return kind_; }

  bool same_branches(const Scenario& a, const Scenario& b) const override {
    return Law::structure(a) == Law::structure(b);
  }

  BatchRunResult simulate(const Simulator& simulation, SampleSink* sink) const override {
    const Coefficients<double> law = Law::coefficients(simulation.scenario());
    BatchRunResult result;
    with_lone_loop(simulation, sink, [&]<class Sensors, bool kLag, bool kPlain, bool kCeiling>() {
      run_alone<Sensors, kLag, kPlain, kCeiling>(simulation, law, sink, result);
    });
    return result;
  }

  std::vector<BatchRunResult> simulate_lanes(
      std::span<const Simulator* const> simulations) const override {
    const std::size_t n = simulations.size();
    if (n == 0 || n > kLaneCount) {
      throw std::invalid_argument("CompiledLaw::simulate_lanes: needs 1 to 4 simulations");
    }
    std::array<Coefficients<double>, kLaneCount> law;
    bool ceilings = true;  // every lane's surface a ceiling: the loop compiles that branch alone
    for (std::size_t i = 0; i < n; ++i) {
      const Simulator& s = *simulations[i];
      if (s.scenario().controller_kind != kind_ || !simulations[0]->batches_with(s) ||
          !same_branches(simulations[0]->scenario(), s.scenario())) {
        throw std::invalid_argument("CompiledLaw::simulate_lanes: simulations that cannot share "
                                    "a batch");
      }
      law[i] = Law::coefficients(s.scenario());
      ceilings = ceilings && s.plant().ceiling();
    }
    for (std::size_t lane = n; lane < kLaneCount; ++lane) law[lane] = law[0];
    std::vector<BatchRunResult> results(n);
    with_sensor_model(simulations[0]->scenario().sensors.model, [&]<class Sensors>() {
      const auto run = [&]<bool kLag>() {
        if (ceilings) {
          run_lanes<Sensors, kLag, true>(simulations, law, results);
        } else {
          run_lanes<Sensors, kLag, false>(simulations, law, results);
        }
      };
      if (simulations[0]->plant().has_lag()) {
        run.template operator()<true>();
      } else {
        run.template operator()<false>();
      }
    });
    return results;
  }

  bool takes_force_setpoint() const override { return Law::kTakesForceSetpoint; }

  std::unique_ptr<BatchEngine> force_setpoint_engine(EpisodeBatch& batch) const override {
    if constexpr (Law::kTakesForceSetpoint) {
      return make_batch_engine<Law>(batch);
    } else {
      (void)batch;
      return nullptr;
    }
  }

 private:
  /// One episode, the law inline. kPlain: no sink and the tool at the centre of gravity, the
  /// contact branch fixed (kCeiling). Cloned: AVX's three-operand encoding saves register
  /// copies, 17 % of a lone step's instructions (callgrind: 1724 to 1437); without FMA its bits
  /// are the baseline copy's.
  template <class Sensors, bool kLag, bool kPlain, bool kCeiling>
  static QUADFORCE_LANE_CLONES void run_alone(const Simulator& simulation,
                                              const Coefficients<double>& law, SampleSink* sink,
                                              BatchRunResult& result) {
    const Simulator* const simulations[1] = {&simulation};
    InlineLaw<Law, double> control(law, Law::structure(simulation.scenario()));
    run_episodes<RunLoop<Sensors, double, kLag, kPlain, kCeiling>>(
        simulations, control, sink, std::span<BatchRunResult>(&result, 1));
  }

  /// Up to four episodes in SIMD lanes, without output.
  template <class Sensors, bool kLag, bool kCeiling>
  static QUADFORCE_LANE_CLONES void run_lanes(std::span<const Simulator* const> simulations,
                                              const std::array<Coefficients<double>, kLaneCount>& law,
                                              std::span<BatchRunResult> results) {
    std::array<const Coefficients<double>*, kLaneCount> of;
    for (std::size_t lane = 0; lane < kLaneCount; ++lane) of[lane] = &law[lane];
    InlineLaw<Law, Lanes4> control(
        gather_lanes<Law::template Coefficients, Lanes4>(
            of, [](const Coefficients<double>& c) -> auto& { return c; }),
        Law::structure(simulations[0]->scenario()));
    run_episodes<RunLoop<Sensors, Lanes4, kLag, true, kCeiling>>(simulations, control, nullptr,
                                                                 results);
  }

  std::string kind_;
};

}  // namespace quadforce::engine
