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
#include "quadforce/control/paper_controller.hpp"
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

/// One run: its summary, and the divergence that stopped it if one did (the summary then holds
/// the metrics up to the divergence, status kDiverged).
struct BatchRunResult {
  RunSummary summary;
  std::optional<SimulationDiverged> diverged;
};

class Simulator {
 public:
  /// Checks the time plan (throws std::invalid_argument).
  explicit Simulator(const Scenario& scenario);

  /// Runs the whole duration with `controller` (reset first). `sink` may be null (no
  /// trajectory); it receives every sample up to a divergence. Throws SimulationDiverged. A
  /// PaperController's law runs inline, its memory held in the loop (its own is not advanced).
  RunSummary run(Controller& controller, SampleSink* sink) const;

  /// run() without the throw: a divergence ends the run with its summary up to then (status
  /// kDiverged, diverged_time_s, diverged_cause) and `diverged` set; `sink` has every sample
  /// before it (all finite).
  BatchRunResult simulate(Controller& controller, SampleSink* sink) const;

  /// Whether `other` can run in one batch with this simulator: the same physics and control
  /// steps and number of steps, plants that lanes can step together (tools at the centre of gravity, the same motor-lag setting), and the same
  /// controller structure (derivative source; force-loop mode, engagement and sign), so that
  /// every branch of the loop is the same in all lanes. Numbers may differ.
  bool batches_with(const Simulator& other) const;

  /// Runs up to kLaneCount simulations at once, simulations[i] driven by controllers[i] (each
  /// built from simulations[i]'s scenario), the whole pipeline in SIMD lanes: plant, contact,
  /// sensors, controllers, envelope. Every result, summary or divergence, equals what
  /// simulations[i].run(*controllers[i], nullptr) gives, bit for bit. All must batch with the
  /// first, and the controllers must share its structure (std::invalid_argument otherwise).
  /// The controllers' own state is not advanced.
  static std::vector<BatchRunResult> run_batch(std::span<const Simulator* const> simulations,
                                               std::span<const PaperController* const> controllers);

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

  /// run_batch's loop: the engine's tick (engine/advance.hpp) in lanes, compiled once per
  /// instruction set (engine/run_loops.cpp).
  template <class Sensors, bool kLag, bool kCeiling>
  static void run_lanes(std::span<const Simulator* const> simulations,
                        std::span<const PaperController* const> controllers,
                        std::span<BatchRunResult> results);
  /// run's loop: the engine's tick on one episode, the paper's law inline (kInlineLaw: the
  /// controller is a PaperController), another controller through its virtual update. kPlain:
  /// no sink and the tool at the centre of gravity, the contact branch fixed (kCeiling). One
  /// function per case, compiled once per instruction set: a function holding all four loops
  /// took one episode 5 % more instructions per step.
  template <class Sensors, bool kLag, bool kPlain, bool kCeiling, bool kInlineLaw>
  static void run_alone(const Simulator& simulation, Controller& controller, SampleSink* sink,
                        BatchRunResult& result);
  /// Picks run's run_alone: sensor model, lag, plain, the controller's kind.
  static void run_one(const Simulator& simulation, Controller& controller, SampleSink* sink,
                      BatchRunResult& result);
  /// Picks run_batch's run_lanes: sensor model and lag (the same in every lane: batches_with).
  static void run_batch_lanes(std::span<const Simulator* const> simulations,
                              std::span<const PaperController* const> controllers,
                              std::span<BatchRunResult> results);

  Scenario scenario_;
  Plant plant_;
  /// The structure of the paper's controller the scenario describes (what batches_with
  /// compares: lanes share their law's branches).
  ClosedLoopStructure structure_;
  TickPlan ticks_;
  EnvelopeLimits<double> envelope_;
  double ticks_per_second_;  ///< 1 / physics_dt if that is a whole number, else 0
};

}  // namespace quadforce
