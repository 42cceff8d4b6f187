// What drives the rotors each control period: the paper's closed loop, or a recorded
// open-loop input table (replay).
#pragma once

#include <array>
#include <limits>
#include <utility>
#include <vector>

#include "quadforce/control/flight_controller.hpp"
#include "quadforce/control/force_controller.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// Measurements available to a commander at a control update (ideal sensors).
struct ControlInputs {
  double t_s = 0.0;
  FlightMeasurement flight;
  double f_measured_N = 0.0;  ///< force sensor: contact force, compressive positive (N)
};

/// A commander's rotor command and the signals it worked with (for the trajectory log).
struct ControlOutputs {
  Vec4 rotor_command_N = Vec4::Zero();  ///< [F_F, F_B, F_R, F_L] before thrust limits (N)
  Vec4 U = Vec4::Zero();                ///< [u_T (N), u_phi, u_theta, u_psi (N m)]
  FlightReference scheduled;            ///< references from the schedules (z_ref, angles)
  double z_c_m = 0.0;                   ///< force-loop correction (m)
  double z_cmd_m = 0.0;                 ///< reference tracked by the altitude loop (m)
  double f_desired_N = 0.0;             ///< desired contact force (N)
  bool force_control_engaged = false;
};

class Commander {
 public:
  virtual ~Commander() = default;
  virtual void reset() = 0;
  /// One control update with period dt_s; sets every field of `out` (written in place: the
  /// simulator's sample holds it). Implementations do not allocate or do I/O.
  virtual void update(const ControlInputs& inputs, double dt_s, ControlOutputs& out) = 0;
};

/// Evaluates all reference schedules at t.
FlightReference scheduled_reference(const References& references, double t_s);

/// All reference schedules at one time.
struct ReferencesAt {
  FlightReference flight;
  double force_N = 0.0;
};

/// Evaluates the reference schedules at control times that mostly grow, each in O(1)
/// (Schedule::at), and each only when the value it last gave has stopped holding; a schedule
/// in a ramp follows the ramp's formula until the ramp ends. The same values as
/// scheduled_reference and references.force_N(t).
class ReferenceTracker {
 public:
  explicit ReferenceTracker(References references) : references_(std::move(references)) {}
  void reset() {
    held_ = {};
    ramp_count_ = 0;
    all_from_s_ = kNever;
    all_until_s_ = -kNever;
  }
  /// The references at t_s. Inline: while every schedule holds or ramps, it is two comparisons
  /// and the ramps' values.
  const ReferencesAt& at(double t_s) {
    if (!(t_s >= all_from_s_ && t_s < all_until_s_)) {
      refresh(t_s);
    } else {
      for (std::size_t i = 0; i < ramp_count_; ++i) {
        value(ramping_[i]) = held_[ramping_[i]].ramp.value_at(t_s);
      }
    }
    return current_;
  }

 private:
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  static constexpr std::size_t kSchedules = 5;  ///< z, roll, pitch, yaw, force
  /// What one schedule last gave holds, or follows `ramp`, over [from_s, until_s).
  struct Held {
    std::size_t passed = 0;  ///< Schedule::at's count of changes over
    double from_s = kNever;
    double until_s = -kNever;
    bool ramping = false;
    Schedule::Ramp ramp;  ///< while ramping
  };
  /// Evaluates the schedules whose values no longer hold at t_s.
  void refresh(double t_s);
  /// Schedule i's current value, and the schedule, in held_'s order.
  double& value(std::size_t schedule) {
    switch (schedule) {
      case 0: return current_.flight.z_m;
      case 1: return current_.flight.roll_rad;
      case 2: return current_.flight.pitch_rad;
      case 3: return current_.flight.yaw_rad;
      default: return current_.force_N;
    }
  }
  const Schedule& schedule(std::size_t i) const {
    switch (i) {
      case 0: return references_.z_m;
      case 1: return references_.roll_rad;
      case 2: return references_.pitch_rad;
      case 3: return references_.yaw_rad;
      default: return references_.force_N;
    }
  }

  References references_;
  std::array<Held, kSchedules> held_{};
  std::array<std::size_t, kSchedules> ramping_{};  ///< the schedules that ramp, first ramp_count_
  std::size_t ramp_count_ = 0;
  ReferencesAt current_;
  double all_from_s_ = kNever;  ///< every value holds or ramps over [all_from_s_, all_until_s_)
  double all_until_s_ = -kNever;
};

/// The paper's closed loop per lane: its numbers, structure and state.
template <class T>
struct ClosedLoopCoefficients {
  ForceControlCoefficients<T> force;
  FlightControllerCoefficients<T> flight;
};

/// What changes the closed loop's law rather than its numbers (the same in every lane).
struct ClosedLoopStructure {
  ForceControlStructure force;
  DerivativeSource derivative = DerivativeSource::kError;
  bool operator==(const ClosedLoopStructure&) const = default;
};

/// The closed loop's structure in a scenario.
ClosedLoopStructure closed_loop_structure(const Scenario& scenario);

template <class T>
struct ClosedLoopMemory {
  ForceControlMemory<T> force;
  FlightControllerMemory<T> flight;
};

template <class T>
struct ClosedLoopOutput {
  BasicForceControlOutput<T> force;
  FlightLawOutput<T> flight;
};

/// One update of the force loop (section 3) around the flight controller (section 2) at time
/// t_s: the force loop corrects the scheduled altitude s.z_ref_m (eq. 12, z'_d = z_d + z_c),
/// which the altitude loop then tracks. Written once for one lane or several.
template <class T>
[[gnu::always_inline]] inline ClosedLoopOutput<T> closed_loop_law(
    const ClosedLoopCoefficients<T>& c, const ClosedLoopStructure& structure,
    ClosedLoopMemory<T>& m, double t_s, FlightSignals<T> s, const T& f_measured_N,
    const T& f_desired_N, double dt_s) {
  ClosedLoopOutput<T> out;
  out.force = force_control_law(c.force, structure.force, m.force, t_s, s.z_ref_m, f_measured_N,
                                f_desired_N);
  s.z_ref_m = out.force.z_cmd_m;
  out.flight = flight_control_law(c.flight, structure.derivative, m.flight, s, dt_s);
  return out;
}

/// The paper's controller: closed_loop_law on one lane, with its reference schedules.
class ClosedLoopCommander final : public Commander {
 public:
  explicit ClosedLoopCommander(const Scenario& scenario);
  void reset() override;
  void update(const ControlInputs& inputs, double dt_s, ControlOutputs& out) override;

  const ClosedLoopCoefficients<double>& coefficients() const { return coefficients_; }
  const ClosedLoopStructure& structure() const { return structure_; }
  /// The schedules, for a batch that runs this commander's law in a lane.
  ReferenceTracker& references() { return references_; }

 private:
  ReferenceTracker references_;
  ClosedLoopCoefficients<double> coefficients_;
  ClosedLoopStructure structure_;
  ClosedLoopMemory<double> memory_;
};

/// One row of an open-loop rotor input table: from t_s on, the rotors are commanded F_N.
struct RotorInputRow {
  double t_s = 0.0;
  Vec4 rotor_forces_N = Vec4::Zero();
};

/// Replays rotor forces, each row held until the next row's time. The schedules are only
/// logged (z_cmd = z_ref, z_c = 0); no controller runs.
class OpenLoopCommander final : public Commander {
 public:
  /// rows: non-empty, first at t = 0, strictly increasing times (throws otherwise).
  OpenLoopCommander(std::vector<RotorInputRow> rows, const Scenario& scenario);
  void reset() override { next_row_ = 0; }
  void update(const ControlInputs& inputs, double dt_s, ControlOutputs& out) override;

 private:
  std::vector<RotorInputRow> rows_;
  References references_;
  RotorMixer mixer_;
  std::size_t next_row_ = 0;
};

}  // namespace quadforce
