// What a driver attaches to the engine's tick (engine/advance.hpp) to watch it: an observer
// sees every tick after its control stage, in lane form, and reads the truth (the state, the
// sense stage's contact and angles), never the measurement. A whole run attaches the metrics
// (RunMetrics) and, with a SampleSink, the trajectory (Samples); a step-by-step driver attaches
// the metrics and, for an episode it records, its trajectory. An observer has
//   observe(state, lanes)      at each tick
//   observe_lanes(state, lanes, mask)  the tick for some lanes alone (a paused driver's last)
//   record()                   where a control update writes its logged signals, or nullptr
//   on_references(lane, r)     each lane's references at each control update (with a record)
// Private to the library, like advance.hpp.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <type_traits>
#include <utility>

#include "quadforce/engine/advance.hpp"

namespace quadforce::engine {

/// Watches nothing: the loop it is given compiles to the stages alone.
struct NoObserver {
  template <class S, class Lanes>
  [[gnu::always_inline]] void observe(const S&, const Lanes&) {}
  template <class S, class Lanes, class M>
  void observe_lanes(const S&, const Lanes&, const M&) {}
  static constexpr ControllerOutput* record() { return nullptr; }
  void on_references(std::size_t, const ReferencesAt&) {}
};

/// Lane `lane` of `every_tick`, and its accumulator, start measuring the run of `scenario`.
template <class L>
void start_lane_metrics(episode::LaneMetrics<L>& every_tick, std::size_t lane,
                        const Scenario& scenario,
                        std::optional<episode::MetricsAccumulator>& accumulator) {
  episode::LaneMetrics<double> fresh;
  fresh.band = scenario.metrics.force_band;
  fresh.impact_window_s = scenario.metrics.impact_window_s;
  const SurfaceCoefficients<double> surface = coefficients_of(scenario.plant.surface);
  const Vec3& r_B = scenario.plant.vehicle.tool_offset_B_m;
  for (int i = 0; i < 3; ++i) {
    fresh.into_surface_W[i] = surface.into_surface_W[i];
    fresh.tool_B_m[i] = r_B[i];
  }
  fresh.tool_offset = !r_B.isZero(0.0);
  fresh.tilted_surface = surface.into_surface_W[0] != 0.0 || surface.into_surface_W[1] != 0.0;
  fresh.has_planes = !scenario.plant.planes.empty();
  fresh.slip_speed_sq = scenario.metrics.slip_speed_m_s * scenario.metrics.slip_speed_m_s;
  every_tick.set_lane_to(lane, fresh);
  accumulator.emplace(scenario.metrics, scenario.time.duration_s, scenario.time.physics_dt_s,
                      scenario.plant.planes.size());
}

/// The run's metrics (sim/metrics.hpp): the every-tick part in lane form, the end windows in
/// the driver's accumulators, and the summary per lane. Two forms:
/// - a whole run's own: EveryTick = LaneMetrics<L>, held by value (so that the run keeps it in
///   registers), and Accumulators an array of kLanesOf<L> std::optional<MetricsAccumulator>,
///   held in the observer, which a run keeps beside its loop;
/// - a step-by-step driver's, kept from step to step in the driver: EveryTick =
///   LaneMetrics<L>& (a step of one tick updates it where it is; a copy in and out cost the
///   batch some 50 instructions per episode step) and Accumulators an array of pointers.
/// kPlainCeiling: the loop's every lane presses a plain ceiling with the tool at the centre of
/// gravity (ContactBranch::kCeiling; LaneMetrics::add).
template <class L, class Accumulators, class EveryTick = episode::LaneMetrics<L>,
          bool kPlainCeiling = false>
class RunMetrics {
 public:
  static constexpr std::size_t kLanes = kLanesOf<L>;

  /// `every_tick`: the lanes' every-tick part so far; `lanes[i]`: lane i's accumulator (both
  /// started by start_lane_metrics).
  RunMetrics(EveryTick every_tick, Accumulators lanes)
      : every_tick_(every_tick), lane_(std::move(lanes)) {
    for (const auto& a : lane_) {
      end_windows_start_s_ = std::min(end_windows_start_s_, a->end_windows_start_s());
    }
  }
  /// No lane yet: a whole run starts each (restart_lane; Accumulators of optionals).
  RunMetrics() : every_tick_{} {}

  /// Lane `lane` measures the run of `scenario` from its start (a whole run's own lanes).
  void restart_lane(std::size_t lane, const Scenario& scenario) {
    start_lane_metrics(every_tick_, lane, scenario, lane_[lane]);
    end_windows_start_s_ = std::min(end_windows_start_s_, lane_[lane]->end_windows_start_s());
  }

  /// What the metrics read of s's tick.
  template <class S>
  [[gnu::always_inline]] static episode::TickView<L> tick_view(const S& s) {
    return {s.t_s,
            &s.x[0],
            s.truth.contact,
            s.truth.euler,
            s.reference.z_m,
            s.reference.yaw_rad,
            s.reference.force_N,
            s.saturated};
  }

  template <class S, class Lanes>
  [[gnu::always_inline]] void observe(const S& s, const Lanes& lanes) {
    const Mask<L> outside = every_tick_.template add<kPlainCeiling>(tick_view(s));
    // The windows at the end of the run, per lane: one test on the usual path.
    if (any(s.t_s >= broadcast<L>(end_windows_start_s_))) [[unlikely]] {
      for (std::size_t i = 0; i < lanes.n; ++i) {
        if (lanes.running[i]) end_windows(s, i, lane_value(outside, i) != 0);
      }
    }
  }

  /// The tick of s observed for the lanes of `only` alone (their last tick, where a
  /// step-by-step driver pauses and the others wait for their next command).
  /// (All lanes add the tick, each lane's alone as the rules are; the others get their
  /// numbers back.)
  template <class S, class Lanes>
  void observe_lanes(const S& s, const Lanes& lanes, const Mask<L>& only) {
    const episode::LaneMetrics<L> before = every_tick_;
    const Mask<L> outside = every_tick_.template add<kPlainCeiling>(tick_view(s));
    for (std::size_t i = 0; i < lanes.n; ++i) {
      if (!lanes.running[i] || lane_value(only, i) == 0) {
        every_tick_.set_lane_to(i, before.lane(i));
      } else if (lane_value(s.t_s, i) >= end_windows_start_s_) {
        end_windows(s, i, lane_value(outside, i) != 0);
      }
    }
  }
  static constexpr ControllerOutput* record() { return nullptr; }
  void on_references(std::size_t, const ReferencesAt&) {}

  /// Lane `lane`'s summary after `steps` RK4 steps; `completed`: it reached its duration (else
  /// it diverged: mark_diverged then sets the status, time and cause).
  RunSummary finish(std::size_t lane, long long steps, bool completed) const {
    return lane_[lane]->finish(steps, completed, every_tick_.lane(lane));
  }

 private:
  // Inline, as every use of every_tick_ in the loop: a call taking `this` would hold the
  // every-tick part in memory rather than in registers (+4 % of a lone run's instructions).
  template <class S>
  [[gnu::always_inline]] void end_windows(const S& s, std::size_t i, bool outside) {
    const double f_i = lane_value(s.truth.contact.normal_force_N, i);
    lane_[i]->add_end_windows(lane_value(s.t_s, i), f_i, f_i - lane_value(s.reference.force_N, i),
                              outside, lane_value(every_tick_.contact, i) != 0,
                              lane_value(every_tick_.contact_time_s, i),
                              lane_value(s.reference.z_m, i) - lane_value(s.x[2], i));
  }

  EveryTick every_tick_;
  Accumulators lane_{};
  double end_windows_start_s_ = std::numeric_limits<double>::infinity();  ///< the earliest lane's
};

/// r, the summary of a lane that d stopped: its status, the time and the cause. (The whole
/// run's on_end writes its summary in place, as finish and this: a summary() that returned the
/// marked copy cost the lone run 4 % of its instructions, callgrind, GCC 12.)
inline void mark_diverged(RunSummary& r, const SimulationDiverged& d) {
  r.status = EpisodeStatus::kDiverged;
  r.diverged_time_s = d.time_s();
  r.diverged_cause = d.cause();
}

/// The trajectory of one episode, lane `lane` of the loop, from its start: a Sample to `sink`
/// (null: none) every output_every ticks, with the signals of the control update in force.
class Samples {
 public:
  Samples(SampleSink* sink, long long output_every, const SensorPlan& plan,
          std::size_t lane = 0)
      : sink_(sink), output_every_(output_every), plan_(plan), lane_(lane) {}

  /// The lane whose control updates write record().
  std::size_t lane() const { return lane_; }

  template <class S, class Lanes>
  void observe(const S& s, const Lanes& lanes) {
    if (sink_ == nullptr || lane_value(s.tick, lane_) != double(next_output_) ||
        !lanes.running[lane_]) [[likely]] {
      return;
    }
    using L = std::remove_cvref_t<decltype(s.t_s)>;
    next_output_ += output_every_;
    sample_.t_s = lane_value(s.t_s, lane_);
    sample_.state = batch_detail::lane_of<L, S::kLag>(s.x, lane_, held_command(s.command, lane_));
    sample_.euler = {lane_value(s.truth.euler.roll_rad, lane_),
                     lane_value(s.truth.euler.pitch_rad, lane_),
                     lane_value(s.truth.euler.yaw_rad, lane_)};
    // The sense stage's, of this tick.
    sample_.contact = contact_state_of(one_lane(s.truth.contact, lane_));
    // What the force sensor reads at this tick (the truth itself with ideal sensors).
    sample_.f_measured_N =
        S::Sensors::force_reading(s.sensor, true_state<L>(s.x, s.truth), s.tick, plan_, lane_);
    sink_->on_sample(sample_);
  }
  /// A step-by-step driver's last tick of the lanes of `only`: no control update comes
  /// first, so the sample shows the command held.
  template <class S, class Lanes, class M>
  void observe_lanes(const S& s, const Lanes& lanes, const M& only) {
    if (sink_ != nullptr && lane_value(only, lane_) != 0) observe(s, lanes);
  }
  ControllerOutput* record() { return sink_ != nullptr ? &sample_.control : nullptr; }
  void on_references(std::size_t lane, const ReferencesAt& r) {
    if (lane == lane_) sample_.references = r;
  }

 private:
  SampleSink* sink_;
  long long output_every_;
  SensorPlan plan_;
  std::size_t lane_;
  long long next_output_ = 0;
  Sample sample_;  ///< its control part written at the control updates and held in between
};

/// Two observers, in order.
template <class A, class B>
struct BothObservers {
  A& a;
  B& b;
  template <class S, class Lanes>
  [[gnu::always_inline]] void observe(const S& s, const Lanes& lanes) {
    a.observe(s, lanes);
    b.observe(s, lanes);
  }
  template <class S, class Lanes, class M>
  void observe_lanes(const S& s, const Lanes& lanes, const M& only) {
    a.observe_lanes(s, lanes, only);
    b.observe_lanes(s, lanes, only);
  }
  ControllerOutput* record() {
    ControllerOutput* r = a.record();
    return r != nullptr ? r : b.record();
  }
  void on_references(std::size_t lane, const ReferencesAt& r) {
    a.on_references(lane, r);
    b.on_references(lane, r);
  }
};

}  // namespace quadforce::engine
