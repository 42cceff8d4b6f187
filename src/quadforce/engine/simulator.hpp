// The simulator: runs a scenario's tick pipeline (engine/advance.hpp) for its whole duration,
// RK4 physics every tick, a control update every control_every ticks (the command held in
// between), a trajectory sample every output_every ticks; one episode, or up to four in SIMD
// lanes.
#pragma once

#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "quadforce/control/controller.hpp"
#include "quadforce/model/plant.hpp"
#include "quadforce/sim/envelope.hpp"
#include "quadforce/sim/metrics.hpp"
#include "quadforce/sim/references.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// Everything recorded at one tick.
struct Sample {
  double t_s = 0.0;
  VehicleState state;               ///< filled for the samples a SampleSink receives
  EulerZYX euler;                   ///< roll, pitch, yaw (rad); yaw unwrapped (continuous)
  ContactState contact;             ///< true contact (f_contact = contact.normal_force_N)
  double f_measured_N = 0.0;        ///< force-sensor reading (N)
  ReferencesAt references;          ///< the references of the last control update
  ControllerOutput control;         ///< the command in force and the signals behind it
};

class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void on_sample(const Sample& sample) = 0;
};

/// One run's result, alone or as a lane of a batch (hence the name): its summary, and the
/// divergence that stopped it if one did (the summary then holds the metrics up to the
/// divergence, status kDiverged).
struct BatchRunResult {
  RunSummary summary;
  std::optional<SimulationDiverged> diverged;
};

class Simulator {
 public:
  /// Checks the time plan (throws std::invalid_argument).
  explicit Simulator(const Scenario& scenario);

  /// Runs the whole duration with `controller` (reset first), through its virtual update.
  /// `sink` may be null (no trajectory); it receives every sample up to a divergence. Throws
  /// SimulationDiverged. (A kind's compiled law runs inline: CompiledLaw::simulate.)
  RunSummary run(Controller& controller, SampleSink* sink) const;

  /// run() without the throw: a divergence ends the run with its summary up to then (status
  /// kDiverged, diverged_time_s, diverged_cause) and `diverged` set; `sink` has every sample
  /// before it (all finite).
  BatchRunResult simulate(Controller& controller, SampleSink* sink) const;

  /// Whether `other` can run in one batch of lanes with this simulator as far as the engine
  /// goes: the same physics and control steps and number of steps, the same controller kind
  /// and sensors (model and parameters), plants that lanes can step together (tools at the centre of gravity,
  /// the same motor-lag setting). Numbers may differ. The kind's law decides the rest
  /// (CompiledLaw::same_branches, engine/compiled_law.hpp).
  bool batches_with(const Simulator& other) const;

  const Plant& plant() const { return plant_; }
  const Scenario& scenario() const { return scenario_; }
  const TickPlan& ticks() const { return ticks_; }
  const EnvelopeLimits<double>& envelope() const { return envelope_; }
  /// 1 / physics_dt if that is a whole number, else 0 (time_of's two rules).
  double ticks_per_second() const { return ticks_per_second_; }
  /// t_k (s) of tick k: k / rate when 1 / physics_dt is a whole number of ticks per second
  /// (so that t = 10.008 prints as 10.008), else k * physics_dt. Inline: every tick asks.
  double time_of(long long k) const {
    return ticks_per_second_ > 0.0 ? double(k) / ticks_per_second_
                                   : double(k) * scenario_.time.physics_dt_s;
  }
  /// The scenario's initial state.
  VehicleState initial_state() const;
  /// Throws SimulationDiverged at t_s when x is outside the envelope.
  void check_envelope(const VehicleState& x, double t_s) const;
  /// Names the first envelope bound that x breaks (out of line: the rare path).
  [[noreturn]] void throw_diverged(const VehicleState& x, double t_s) const;

 private:
  friend class EpisodeBatch;  // steps episodes of simulators one control period at a time

  /// run's loop: the engine's tick on one episode, the controller through its virtual update.
  /// kPlain: no sink and the tool at the centre of gravity, the contact branch fixed
  /// (kCeiling). One function per case, compiled once per instruction set
  /// (engine/run_loops.cpp): a function holding all the loops took one episode 5 % more
  /// instructions per step.
  template <class Sensors, bool kLag, bool kPlain, bool kCeiling>
  static void run_alone(const Simulator& simulation, Controller& controller, SampleSink* sink,
                        BatchRunResult& result);
  /// Picks run's run_alone: sensor model, lag, plain.
  static void run_one(const Simulator& simulation, Controller& controller, SampleSink* sink,
                      BatchRunResult& result);

  Scenario scenario_;
  Plant plant_;
  TickPlan ticks_;
  EnvelopeLimits<double> envelope_;
  double ticks_per_second_;  ///< 1 / physics_dt if that is a whole number, else 0
};

}  // namespace quadforce
