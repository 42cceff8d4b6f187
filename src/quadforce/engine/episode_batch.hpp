// Episodes advanced one control period at a time, from outside: the engine of a step-by-step
// simulator and of a vectorised environment (the Python module's Simulator and VectorEnv).
// Each step takes an action per episode (rotor thrusts, or the desired force given to the
// compiled law of the scenarios' controller kind) and runs the engine's tick
// (engine/advance.hpp) to the next control tick: control and actuate, then per physics tick
// observe, integrate, test the envelope and sense (engine/batch_engine.hpp). The episodes run
// four at a time in SIMD lanes; each lane gives the bits of its episode run alone by the
// Simulator with the same commands (tested). An episode that ends (diverged, or at its duration) keeps
// its last signals until it is reset; episodes restart one by one (reset), so lanes need not
// be at the same tick.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "quadforce/control/controller.hpp"
#include "quadforce/sim/metrics.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// What an episode's action is, at each control update.
enum class BatchAction {
  /// Rotor thrust commands [F_F, F_B, R_R, F_L] (N), before the rotors' thrust limits: 4 values.
  kRotorThrusts,
  /// The desired contact force f_d (N, compressive positive) handed to the compiled law of the
  /// scenarios' kind (the paper's controller) in place of its `references.force` schedule: 1
  /// value.
  kForceSetpoint,
};

/// Values of one episode's action.
constexpr std::size_t action_size(BatchAction action) {
  return action == BatchAction::kRotorThrusts ? 4 : 1;
}

/// How an episode stands.
enum class EpisodeEnd : std::uint8_t {
  kRunning,   ///< it runs
  kDiverged,  ///< it left the envelope, or its action was not finite (divergence() says which)
  kDuration,  ///< it reached the scenario's duration
};

/// One episode at its current tick (or at the tick it ended): what observations are made of.
/// Frames and units as in ControllerInput (docs/conventions.md).
struct EpisodeSignals {
  long long tick = 0;  ///< physics ticks since the episode's start
  /// What a controller is given at this tick: the measured state and contact (the sensor
  /// model's, sim/sensors.hpp), and the scenario's references at measured.t_s (f_desired_N is
  /// the schedule's, not the action's).
  ControllerInput measured;
  /// The true state and contact at this tick, beside the same time and references: what the
  /// trajectory and the metrics show. With ideal sensors, `measured` itself.
  const ControllerInput& truth() const { return truth_is_measured ? measured : truth_apart; }
  /// The truth where the sensors are not ideal (read it through truth()).
  ControllerInput truth_apart;
  bool truth_is_measured = true;
  double rotor_thrust_N[4] = {};  ///< the rotors' thrust now (N): the lag's states, or the command
  double command_N[4] = {};       ///< the command in force, after the thrust limits (N)
  double penetration_m = 0.0;     ///< tool depth beyond the surface (m); negative when apart
  bool saturated = false;         ///< the thrust limits clip the command in force
  /// kForceSetpoint: the law's force-loop signals at its last update (else 0, z_ref, false).
  double z_c_m = 0.0, z_cmd_m = 0.0;
  bool force_control_engaged = false;
  EpisodeEnd end = EpisodeEnd::kRunning;
};

/// One row of EpisodeBatch::observe, in this order: the time, the measured state (position,
/// velocity, Z-Y-X Euler angles, body rates), the rotors' thrust, the measured normal contact
/// force, and the references f_desired (the schedule's), z_ref and yaw_ref. Units and frames as
/// in ControllerInput (docs/conventions.md): s, m, m/s, rad, rad/s, N.
inline constexpr std::array<const char*, 21> kObservationNames = {
    "t", "x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p",
    "q", "r", "F_F", "F_B", "F_R", "F_L", "f_contact", "f_desired", "z_ref", "yaw_ref"};
inline constexpr std::size_t kObservationSize = kObservationNames.size();

/// Episode signals s as an observation row (kObservationNames) into row[0, kObservationSize).
void observation_row(const EpisodeSignals& s, double* row);

/// The force-tracking reward of one step (a vector environment's default, docs/python.md):
/// minus the normal-force error relative to the desired force (at least 1 N), minus the tilt
/// acos(cos roll cos pitch) (rad), minus 0.1 while the thrust limits clip. All of the truth.
inline double force_tracking_reward(double f_contact_N, double f_desired_N,
                                    double cos_roll_cos_pitch, bool saturated) {
  const double scale = std::max(std::abs(f_desired_N), 1.0);
  const double tilt_rad = std::acos(std::clamp(cos_roll_cos_pitch, -1.0, 1.0));
  return -std::abs(f_contact_N - f_desired_N) / scale - tilt_rad - (saturated ? 0.1 : 0.0);
}
/// The same of episode signals s (their truth).
inline double force_tracking_reward(const EpisodeSignals& s) {
  const ControllerInput& m = s.truth();
  return force_tracking_reward(m.f_contact_N, m.f_desired_N, m.cos_roll_cos_pitch, s.saturated);
}

class Simulator;
class SampleSink;
class CompiledLaw;
class EpisodeBatch;
namespace engine {
class BatchEngine;
template <class Sensors, class L, bool kLag, bool kCeiling, bool kTool, class Law>
struct LaneEngine;
template <class Law>
std::unique_ptr<BatchEngine> make_batch_engine(EpisodeBatch& batch);
}  // namespace engine

class EpisodeBatch {
 public:
  /// One episode per scenario, each at its start (reset). They must run in lanes together: the
  /// same physics and control periods, sensors, motor-lag setting and kind of surface (a
  /// ceiling, or not), tools at the centre of gravity (but for a batch of one); with
  /// kForceSetpoint, the law's kind with one structure (CompiledLaw::same_branches). Durations
  /// may differ. Throws std::invalid_argument naming the first scenario that does not fit, and
  /// why.
  /// `law`: the compiled law (engine/compiled_law.hpp) of the scenarios' controller kind,
  /// needed for kForceSetpoint (a kind's law from the registry, kinds/controller_registry.hpp).
  EpisodeBatch(std::span<const Scenario> scenarios, BatchAction action,
               const CompiledLaw* law = nullptr);
  ~EpisodeBatch();
  EpisodeBatch(const EpisodeBatch&) = delete;
  EpisodeBatch& operator=(const EpisodeBatch&) = delete;

  std::size_t size() const { return episodes_.size(); }
  BatchAction action() const { return action_; }

  /// Episode i again from its scenario's initial state.
  void reset(std::size_t i);
  /// Episode i from `scenario`'s initial state, with its parameters (it must fit the batch as
  /// in the constructor; std::invalid_argument otherwise, episode i unchanged).
  void reset(std::size_t i, const Scenario& scenario);

  /// Advances every running episode by one control period (the last may be cut by the
  /// duration), episode i with actions[i * action_size(action()) ...]. Episodes that have
  /// ended stay as they were (their actions are not read), and so do those with hold[i] != 0
  /// (hold empty: none; a vector environment's episodes just reset). No allocation but on a
  /// divergence.
  void step(std::span<const double> actions, std::span<const std::uint8_t> hold = {});

  /// Records episode i's trajectory into `sink` from its next reset on, until it ends (null:
  /// no episode recorded; one episode at a time). The samples are those Simulator::simulate
  /// gives a sink for the same commands, but for the last tick when it is a control tick:
  /// there no command is asked for, and its sample shows the command held. With rotor-thrust
  /// actions the control signals are those of a controller without logged signals (the
  /// command, its wrench, z_cmd = z_ref). `sink` must outlive the recording.
  void record(std::size_t i, SampleSink* sink);

  /// Episode i at its current tick. A step leaves the running episodes' signals in the lanes;
  /// they are written out here, when asked for (so a batch is read from one thread at a time,
  /// as it is stepped).
  const EpisodeSignals& signals(std::size_t i) const;
  /// How episode i stands (signals(i).end, without writing its signals out).
  EpisodeEnd end(std::size_t i) const { return episodes_[i].signals.end; }
  /// Every episode's observation row (kObservationNames) into rows[i * kObservationSize ...],
  /// and (rewards not empty) its force_tracking_reward into rewards[i]: the numbers of
  /// observation_row(signals(i)) and force_tracking_reward(signals(i)), bit for bit, taken
  /// from the lanes without writing the signals out. rows: size() * kObservationSize values;
  /// rewards: size() or none.
  void observe(std::span<double> rows, std::span<double> rewards = {}) const;
  /// Episode i's summary once it has ended (signals(i).end != kRunning): the metrics of
  /// Simulator::run for the same commands, bit for bit (its status, divergence time and cause
  /// when it diverged). Not meaningful while it runs.
  const RunSummary& summary(std::size_t i) const { return episodes_[i].summary; }
  /// Why episode i diverged (SimulationDiverged's cause), or empty.
  const std::string& divergence(std::size_t i) const { return episodes_[i].cause; }
  const Scenario& scenario(std::size_t i) const;
  /// Physics ticks per control period (every episode's).
  long long control_every() const { return control_every_; }

 private:
  template <class Sensors, class L, bool kLag, bool kCeiling, bool kTool, class Law>
  friend struct engine::LaneEngine;  // the lanes and their step (engine/batch_engine.hpp)
  template <class Law>
  friend std::unique_ptr<engine::BatchEngine> engine::make_batch_engine(EpisodeBatch& batch);

  struct Episode {
    std::unique_ptr<const Simulator> simulator;
    RunSummary summary;  ///< once it has ended
    /// As the last reset, end or signals() wrote them; `end` always current. Written out of
    /// the lanes when asked for (signals()) while not `signals_current`.
    mutable EpisodeSignals signals;
    mutable bool signals_current = true;
    std::string cause;
  };
  /// Why `scenario` cannot join this batch (its simulator given), or empty.
  std::string misfit(const Scenario& scenario, const Simulator& simulator) const;
  /// Episode i of `scenario`: its simulator and (kForceSetpoint) controller; throws
  /// std::invalid_argument naming the episode and misfit()'s reason.
  Episode make_episode(std::size_t i, const Scenario& scenario) const;

  BatchAction action_;
  const CompiledLaw* law_;  ///< kForceSetpoint
  bool tool_engine_ = false;  ///< one episode with its tool away from the centre of gravity
  long long control_every_ = 1;
  std::vector<Episode> episodes_;
  static constexpr std::size_t kNotRecorded = static_cast<std::size_t>(-1);
  std::size_t recorded_ = kNotRecorded;  ///< the episode record() names
  SampleSink* recording_sink_ = nullptr;
  std::unique_ptr<engine::BatchEngine> engine_;
};

}  // namespace quadforce
