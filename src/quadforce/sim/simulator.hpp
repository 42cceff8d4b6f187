// The multi-rate simulation loop: RK4 physics every tick, a control update every
// control_every ticks (command held in between), a trajectory sample every output_every ticks.
#pragma once

#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "quadforce/control/commander.hpp"
#include "quadforce/model/plant.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// Everything recorded at one tick.
struct Sample {
  double t_s = 0.0;
  VehicleState state;               ///< filled for the samples a SampleSink receives
  EulerZYX euler;                   ///< roll, pitch, yaw (rad); yaw unwrapped (continuous)
  ContactState contact;             ///< true contact (f_contact = contact.normal_force_N)
  double f_measured_N = 0.0;        ///< force-sensor reading (N)
  ControlOutputs control;           ///< the command in force and the signals behind it
};

class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void on_sample(const Sample& sample) = 0;
};

/// Metrics of one run, computed on every physics tick (not on the output samples).
struct RunSummary {
  long long physics_steps = 0;
  std::optional<double> contact_time_s;  ///< first tick with a contact force > 0
  double peak_force_N = 0.0;
  double peak_force_time_s = 0.0;
  double force_overshoot_N = 0.0;  ///< peak force minus the desired force at that tick
  /// Largest contact force within kImpactWindow_s of first contact (the impact; 0 without
  /// contact), and its time.
  double impact_peak_force_N = 0.0;
  std::optional<double> impact_peak_time_s;
  static constexpr double kImpactWindow_s = 1.0;
  /// Last tick with |f - f_d| > 5 % of |f_d|; nullopt if the run ends outside the band.
  std::optional<double> force_settling_time_s;
  double final_force_N = 0.0;  ///< mean contact force over the last second
  double final_z_m = 0.0;
  double max_penetration_m = 0.0;
  double max_tilt_rad = 0.0;
  double yaw_rmse_rad = 0.0;  ///< RMS of yaw_ref - yaw, wrapped into [-pi, pi)
};

/// Thrown when a run leaves the envelope or its state stops being finite.
class SimulationDiverged : public std::runtime_error {
 public:
  SimulationDiverged(double t_s, const std::string& cause);
  double time_s() const { return time_s_; }
  const std::string& cause() const { return cause_; }

 private:
  double time_s_;
  std::string cause_;
};

/// The envelope's bounds per lane (T = double or Lanes4), squared where the test compares
/// squared norms (no square root on the usual path).
template <class T>
struct EnvelopeLimits {
  T max_distance_squared_m2;
  T max_speed_squared_m2_s2;
  T max_body_rate_squared_rad2_s2;
  T cos_max_tilt;
};

/// One run of a batch: its summary, or the divergence that stopped it.
struct BatchRunResult {
  RunSummary summary;
  std::optional<SimulationDiverged> diverged;
};

class Simulator {
 public:
  /// Checks the time plan (throws std::invalid_argument).
  explicit Simulator(const Scenario& scenario);

  /// Runs the whole duration. `sink` may be null (no trajectory); it receives every sample up
  /// to a divergence. Throws SimulationDiverged. The commander is reset first; a
  /// ClosedLoopCommander's law then runs inline with its memory held in the loop, so that its
  /// own memory is not advanced.
  RunSummary run(Commander& commander, SampleSink* sink) const;

  /// Whether `other` can run in one batch with this simulator: the same physics and control
  /// steps and number of steps, plants that lanes can step together (tools at the centre of gravity, the same motor-lag setting), and the same
  /// controller structure (derivative source; force-loop mode, engagement and sign), so that
  /// every branch of the loop is the same in all lanes. Numbers may differ.
  bool batches_with(const Simulator& other) const;

  /// Runs up to kLaneCount simulations at once, simulations[i] driven by commanders[i] (each
  /// built from simulations[i]'s scenario), the whole loop in SIMD lanes: plant, contact,
  /// controllers, envelope. Every result, summary or divergence, equals what
  /// simulations[i].run(*commanders[i], nullptr) gives, bit for bit. All must batch with the
  /// first, and the commanders must share its structure (std::invalid_argument otherwise).
  /// The commanders' schedules are used and reset; their controllers' own state is not.
  static std::vector<BatchRunResult> run_batch(std::span<const Simulator* const> simulations,
                                               std::span<ClosedLoopCommander* const> commanders);

  const Plant& plant() const { return plant_; }
  const TickPlan& ticks() const { return ticks_; }

 private:
  /// The loop of every run (simulator_loop.cpp) on the number type L: double for one episode
  /// (any commander, any tool offset, `sink` optional), Lanes4 for up to four closed-loop
  /// simulations without output (sink null); all with or without motor lag. `control` runs the
  /// control updates. kPlain: no sink and the tool at the centre of gravity (every batch), a
  /// loop without the calls those need. Fills `results` (one per simulation).
  template <class L, bool kLag, bool kPlain, class Control>
  static void run_loop(std::span<const Simulator* const> simulations, Control& control,
                       SampleSink* sink, std::span<BatchRunResult> results);
  /// run_batch's loop: run_loop in lanes, compiled once per instruction set.
  template <bool kLag>
  static void run_lanes(std::span<const Simulator* const> simulations,
                        std::span<ClosedLoopCommander* const> commanders,
                        std::span<BatchRunResult> results);
  /// run's loop: run_loop on one episode, the closed loop's law inline (kInlineLaw: the
  /// commander is a ClosedLoopCommander), another commander through its update. One function
  /// per case, compiled once per instruction set: a function holding all four loops took one
  /// episode 5 % more instructions per step.
  template <bool kLag, bool kPlain, bool kInlineLaw>
  static void run_alone(const Simulator& simulation, Commander& commander, SampleSink* sink,
                        BatchRunResult& result);
  /// Picks run's run_alone: lag, plain, the commander's kind.
  static void run_one(const Simulator& simulation, Commander& commander, SampleSink* sink,
                        BatchRunResult& result);

  VehicleState initial_state() const;
  /// t_k (s) of tick k: k / rate when 1 / physics_dt is a whole number of ticks per second
  /// (so that t = 10.008 prints as 10.008), else k * physics_dt. Inline: every tick asks.
  double time_of(long long k) const {
    return ticks_per_second_ > 0.0 ? double(k) / ticks_per_second_
                                   : double(k) * scenario_.time.physics_dt_s;
  }
  void check_envelope(const VehicleState& x, double t_s) const;
  /// Names the first envelope bound that x breaks (out of line: the rare path).
  [[noreturn]] void throw_diverged(const VehicleState& x, double t_s) const;

  Scenario scenario_;
  Plant plant_;
  TickPlan ticks_;
  EnvelopeLimits<double> envelope_;
  double ticks_per_second_;  ///< 1 / physics_dt if that is a whole number, else 0
};

}  // namespace quadforce
