// The run's metrics (RunSummary), accumulated on every physics tick: the observe stage of the
// engine's tick (engine/observers.hpp). Their definitions are in docs/outputs.md (summary.json);
// metric_fields() is the one table of them that summary.json, results.csv and the CLI's
// printout read. A metric that folds one signal of every tick is an entry of kTickMetrics; the
// others (events such as first contact, and the windows at the end) have rules of their own.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#include "quadforce/model/math.hpp"
#include "quadforce/model/number.hpp"
#include "quadforce/model/surface.hpp"
#include "quadforce/sim/envelope.hpp"
#include "quadforce/sim/scenario.hpp"

namespace quadforce {

/// How a run ended, judged from its metrics (docs/outputs.md, "status").
enum class EpisodeStatus {
  kOk,
  kUnstable,   ///< the force or the altitude keeps oscillating at the end (non-decaying)
  kNoContact,  ///< a force task (f_d > 0 at some tick) that never touches
  kDiverged,   ///< left the envelope or became non-finite; the metrics are those up to then
  kDrifted,    ///< the tool moved along the surface by more than metrics.drift_limit in contact
};
/// "ok", "unstable", "no_contact", "diverged", "drifted".
const char* status_name(EpisodeStatus status);

/// Metrics of one run, computed on every physics tick (not on the output samples). Times are
/// absolute (from t = 0) unless the name says otherwise. A diverged run holds the metrics of
/// the ticks before its divergence.
struct RunSummary {
  EpisodeStatus status = EpisodeStatus::kOk;
  /// RK4 steps taken: N = duration / physics_dt, fewer for a diverged run.
  long long physics_steps = 0;
  std::optional<double> contact_time_s;  ///< first tick with a contact force > 0
  /// Settling: from force_settling_time_from_start_s on, every tick has |f - f_d| <=
  /// force_band |f_d| up to the end; null when the last tick is outside the band, and for an
  /// unstable or diverged run.
  std::optional<double> force_settling_time_from_start_s;
  /// force_settling_time_from_start_s - contact_time_s; null without contact or settling.
  std::optional<double> force_settling_after_contact_s;
  /// Largest contact force within metrics.impact_window of first contact, and its first tick;
  /// null without contact.
  std::optional<double> impact_peak_force_N;
  std::optional<double> impact_peak_time_s;
  double peak_force_N = 0.0;       ///< largest contact force over the run (0 without contact)
  double peak_force_time_s = 0.0;  ///< its first tick (0 without contact)
  double force_overshoot_N = 0.0;  ///< peak force minus the desired force at that tick
  long long contact_losses = 0;    ///< ticks after first contact where f > 0 turned into f = 0
  long long force_error_zero_crossings = 0;  ///< sign changes of f - f_d after first contact
  /// Over the ticks with t >= duration - metrics.final_window: RMS of f - f_d and mean of f;
  /// null when there is no such tick (a run diverged before the window).
  std::optional<double> force_rms_error_N;
  std::optional<double> final_force_N;
  /// Time during which at least one rotor's held command lies outside [thrust_min,
  /// thrust_max] (s): physics_dt per step whose command the limits clip.
  double rotor_saturation_s = 0.0;
  double final_z_m = 0.0;  ///< altitude at the last tick
  double max_penetration_m = 0.0;
  double max_tilt_rad = 0.0;
  double yaw_rmse_rad = 0.0;  ///< RMS of yaw_ref - yaw, wrapped into [-pi, pi)
  /// The tool point's largest displacement along the surface (the part of it normal to the
  /// surface's normal) from where it first touched, over the ticks in contact (m); null
  /// without contact.
  std::optional<double> tool_lateral_drift_m;
  /// Time in contact during which the tool point moves along the surface faster than
  /// metrics.slip_speed (s): physics_dt per such tick.
  double slip_time_s = 0.0;
  /// Each further plane's (environment.planes[i]) largest normal force (N) and largest
  /// penetration (m, from 0 as max_penetration_m); null for a plane the scenario has not.
  std::array<std::optional<double>, kMaxPlanes> plane_peak_force_N;
  std::array<std::optional<double>, kMaxPlanes> plane_max_penetration_m;
  std::optional<double> diverged_time_s;  ///< the time of the divergence (status kDiverged)
  std::string diverged_cause;             ///< what diverged (empty unless kDiverged)
};

/// One metric of RunSummary, as summary.json and results.csv name it.
struct MetricField {
  const char* name;         ///< the key in summary.json and the column of results.csv
  const char* unit;         ///< SI unit, "1" for counts
  const char* description;  ///< one line
  std::optional<double> (*value)(const RunSummary&);  ///< nullopt: JSON null, empty CSV field
  bool is_count = false;    ///< a whole number (written without a fraction in JSON)
};

/// Every metric, in the order of summary.json and results.csv (status is apart: a text).
std::span<const MetricField> metric_fields();

namespace episode {

/// What a metric reads of one tick, in lane form (L = double for one episode): the truth only
/// (the state, the sense stage's contact and angles) and the references of the control update
/// in force. Built by the engine's observer (engine/observers.hpp).
template <class L>
struct TickView {
  const L& t_s;  ///< the tick's time (s)
  /// The flat state (model/plant_rates.hpp): p_W (m) 0-2, v_W (m/s) 3-5, q_WB (x, y, z, w)
  /// 6-9, w_B (rad/s) 10-12, and with motor lag the rotor thrusts (N) 13-16.
  const L* x;
  const ContactWrench<L>& contact;  ///< along the surface's normal
  const EulerAngles<L>& euler;      ///< Z-Y-X (rad), yaw unwrapped
  const L& z_ref_m;
  const L& yaw_ref_rad;
  const L& f_desired_N;
  const Mask<L>& saturated;  ///< the held command is clipped by the thrust limits
};

/// How a tick metric folds its signal over the ticks: one number per lane, started at
/// `initial`, updated by add (compares, selects, adds and products only: each lane gets the
/// bits of its episode run alone), read by result at the end with the count of ticks observed.
namespace reduce {
/// The largest value (std::max's choice, (a < b) ? b : a), from `initial` on.
struct Max {
  double initial;
  template <class T>
  [[gnu::always_inline]] static void add(T& v, const T& x) { v = select(v < x, x, v); }
  static double result(double v, long long) { return v; }
};
/// The smallest value (std::min's choice, (b < a) ? b : a), from `initial` on.
struct Min {
  double initial;
  template <class T>
  [[gnu::always_inline]] static void add(T& v, const T& x) { v = select(x < v, x, v); }
  static double result(double v, long long) { return v; }
};
/// The value at the last tick.
struct Last {
  double initial = 0.0;
  template <class T>
  [[gnu::always_inline]] static void add(T& v, const T& x) { v = x; }
  static double result(double v, long long) { return v; }
};
/// The root mean square over the ticks (0 without ticks).
struct RootMeanSquare {
  double initial = 0.0;
  template <class T>
  [[gnu::always_inline]] static void add(T& v, const T& x) { v += x * x; }
  static double result(double v, long long ticks) {
    return ticks > 0 ? std::sqrt(v / double(ticks)) : 0.0;
  }
};
}  // namespace reduce

/// A metric that folds one signal of every tick: its name, unit and line for summary.json and
/// results.csv, the RunSummary field it fills, its reduction, the signal (a function of a
/// TickView, for one lane type or any), and what becomes of the reduction's result (none: the
/// result itself).
template <class Reduction, class Signal>
struct TickMetric {
  const char* name;
  const char* unit;
  const char* description;
  double RunSummary::*field;
  Reduction reduction;
  Signal signal;
  double (*then)(double) = nullptr;
};
// (Aggregate deduction is C++20's, but clang before 17 has it not: spelled out.)
template <class Reduction, class Signal>
TickMetric(const char*, const char*, const char*, double RunSummary::*, Reduction, Signal)
    -> TickMetric<Reduction, Signal>;
template <class Reduction, class Signal>
TickMetric(const char*, const char*, const char*, double RunSummary::*, Reduction, Signal,
           double (*)(double)) -> TickMetric<Reduction, Signal>;

/// The angle (rad) of a cosine, clamped into [-1, 1].
inline double angle_of_cos(double c) { return std::acos(std::clamp(c, -1.0, 1.0)); }

/// The tick metrics, in the order of summary.json (metric_fields places them). A new one is an
/// entry here and its field in RunSummary: the engine observes it alone and in lanes, the
/// batch keeps it from step to step, Python's summaries carry it (docs/outputs.md defines it).
inline constexpr std::tuple kTickMetrics{
    TickMetric{"final_z_m", "m", "altitude z at the last tick", &RunSummary::final_z_m,
               reduce::Last{}, [](const auto& k) { return k.x[2]; }},
    TickMetric{"max_penetration_m", "m", "largest tool-point penetration",
               &RunSummary::max_penetration_m, reduce::Max{0.0},
               [](const auto& k) { return k.contact.penetration_m; }},
    // The angle itself is taken once, at the end.
    TickMetric{"max_tilt_rad", "rad", "largest angle between z_B and z_W",
               &RunSummary::max_tilt_rad, reduce::Min{1.0},
               [](const auto& k) { return cos_tilt_of(&k.x[6]); }, &angle_of_cos},
    // Wrapped like the yaw controller's error: a reference a full turn away is no error.
    TickMetric{"yaw_rmse_rad", "rad", "RMS of the wrapped yaw error", &RunSummary::yaw_rmse_rad,
               reduce::RootMeanSquare{},
               [](const auto& k) { return wrap_angle(k.yaw_ref_rad - k.euler.yaw_rad); }},
};
inline constexpr std::size_t kTickMetricCount = std::tuple_size_v<decltype(kTickMetrics)>;

/// f(std::integral_constant<std::size_t, I>, metric I) for each tick metric, in order.
template <class F>
[[gnu::always_inline]] inline void for_each_tick_metric(F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) __attribute__((always_inline)) {
    (f(std::integral_constant<std::size_t, I>{}, std::get<I>(kTickMetrics)), ...);
  }(std::make_index_sequence<kTickMetricCount>{});
}

/// Each tick metric's starting value.
template <class L>
std::array<L, kTickMetricCount> tick_metric_starts() {
  std::array<L, kTickMetricCount> v{};
  for_each_tick_metric([&](auto i, const auto& m) { v[i] = broadcast<L>(m.reduction.initial); });
  return v;
}

// `&`, not `&&`: one template serves bool (one episode) and Lanes4 masks, for which `&&` is no
// mask operation. clang's -Wbitwise-instead-of-logical asks for `&&` on the bool instance.
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wbitwise-instead-of-logical"
#endif
/// The metrics' every-tick part, in lane form: one instance serves all the lanes of a loop (L =
/// Lanes4) or one episode (L = double), with no per-lane loop. Only compares, selects, adds and
/// products, each lane's in the order of the scalar rules (docs/outputs.md), so that every lane
/// gets the bits of its episode run alone. The rest (the windows at the end, and finishing) is
/// MetricsAccumulator's, per lane. A lane that stopped keeps being advanced; nothing reads it.
template <class L>
struct LaneMetrics {
  using M = Mask<L>;
  /// A count per lane: a comparison's mask (all ones, -1, where it holds) is subtracted.
  using Count = std::conditional_t<kIsLanes<L>, M, long long>;

  L band{};              ///< metrics.force_band per lane
  L impact_window_s{};   ///< metrics.impact_window per lane (s)
  M contact{};           ///< a tick with f > 0 has been seen
  M touching{};          ///< f > 0 at the last tick
  M force_task{};        ///< f_d > 0 at some tick
  M in_band{};           ///< the last tick in the band
  M last_saturated{};    ///< the last tick's command clipped
  L contact_time_s{};    ///< valid where `contact`
  L impact_end_s{};
  L impact_peak_N{};
  L impact_peak_time_s{};
  L last_error_N{};      ///< the last nonzero f - f_d after first contact
  L in_band_since_s{};
  L peak_force_N{};
  L peak_force_time_s{};
  L force_overshoot_N{};
  std::array<L, kTickMetricCount> tick = tick_metric_starts<L>();  ///< kTickMetrics' folds
  Count contact_losses{};
  Count force_error_zero_crossings{};
  Count saturated_ticks{};
  // The tool along the surface (tool_lateral_drift_m, slip_time_s). Set per lane from the
  // scenario (start_lane_metrics); the defaults are the paper's: a ceiling, the tool at the
  // centre of gravity.
  L into_surface_W[3] = {broadcast<L>(0.0), broadcast<L>(0.0), broadcast<L>(1.0)};  ///< g
  L tool_B_m[3]{};           ///< the tool offset r_B (m, body frame)
  M tool_offset{};           ///< r_B is not zero
  M tilted_surface{};        ///< g is not vertical
  M has_planes{};            ///< environment.planes is not empty
  L slip_speed_sq = broadcast<L>(1e-6);  ///< metrics.slip_speed squared (m^2/s^2)
  L contact_point_W_m[3]{};  ///< the tool point at first contact (valid where `contact`)
  L drift_sq_m2{};           ///< the largest squared displacement along the surface
  Count slip_ticks{};
  L plane_peak_N[kMaxPlanes]{};
  L plane_penetration_m[kMaxPlanes]{};

  static M mask_not(const M& m) {
    if constexpr (kIsLanes<L>) {
      return ~m;
    } else {
      return !m;
    }
  }
  static void count_where(Count& c, const M& m) {
    if constexpr (kIsLanes<L>) {
      c -= m;
    } else {
      c += m;
    }
  }
  /// |x| for comparisons only (-0 and NaN stay as they are: they compare as std::abs's).
  static L abs_of(const L& x) {
    if constexpr (kIsLanes<L>) {
      return select(x < broadcast<L>(0.0), -x, x);
    } else {
      return std::abs(x);
    }
  }

  /// p += R r_B and v += w_W x (R r_B) (world frame): the tool point and its velocity from the
  /// centre's, at flat state x (R of q / |q|).
  static void add_tool_lever(const L* x, const L (&r_B)[3], L (&p)[3], L (&v)[3]) {
    const L q[4] = {x[6], x[7], x[8], x[9]};
    L R0[3], R1[3], R2[3];
    rotation_rows(q, R0, R1, R2);
    const L w_B[3] = {x[10], x[11], x[12]};
    const L r[3] = {dot3(R0, r_B), dot3(R1, r_B), dot3(R2, r_B)};
    const L w[3] = {dot3(R0, w_B), dot3(R1, w_B), dot3(R2, w_B)};
    for (int i = 0; i < 3; ++i) p[i] = p[i] + r[i];
    v[0] = v[0] + (w[1] * r[2] - w[2] * r[1]);
    v[1] = v[1] + (w[2] * r[0] - w[0] * r[2]);
    v[2] = v[2] + (w[0] * r[1] - w[1] * r[0]);
  }

  /// One tick, k; returns where it is outside the force band. kPlainCeiling: every lane's
  /// surface is a ceiling without further planes and its tool at the centre of gravity (a
  /// plain loop's ceiling branch, ContactBranch::kCeiling): their tests are compiled out.
  template <bool kPlainCeiling = false>
  [[gnu::always_inline]] M add(const TickView<L>& k) {
    const L& t = k.t_s;
    // The tool point and its velocity (world frame).
    L p_T[3] = {k.x[0], k.x[1], k.x[2]};
    L v_T[3] = {k.x[3], k.x[4], k.x[5]};
    if constexpr (!kPlainCeiling) {
      if (any(tool_offset)) [[unlikely]] add_tool_lever(k.x, tool_B_m, p_T, v_T);
    }
    const L& f = k.contact.normal_force_N;
    const L& f_d = k.f_desired_N;
    const L zero = broadcast<L>(0.0);
    const L e = f - f_d;
    force_task |= f_d > zero;
    const M now_touching = f > zero;
    // (Before first contact nothing touched: `touching` is false there.)
    count_where(contact_losses, touching & mask_not(now_touching));
    touching = now_touching;
    if constexpr (kIsLanes<L>) {
      // After first contact (before this tick): the impact peak and the crossings.
      const M impact = contact & (t <= impact_end_s) & (f > impact_peak_N);
      impact_peak_N = select(impact, f, impact_peak_N);
      impact_peak_time_s = select(impact, t, impact_peak_time_s);
      // A sign change of e against the last nonzero e (e = 0 exactly is no sign).
      count_where(force_error_zero_crossings, contact & (e * last_error_N < zero));
      last_error_N = select(contact & (e != zero), e, last_error_N);
      // First contact.
      const M first = mask_not(contact) & now_touching;
      contact_time_s = select(first, t, contact_time_s);
      impact_end_s = select(first, t + impact_window_s, impact_end_s);
      impact_peak_N = select(first, f, impact_peak_N);
      impact_peak_time_s = select(first, t, impact_peak_time_s);
      last_error_N = select(first, e, last_error_N);
      for (int i = 0; i < 3; ++i) {
        contact_point_W_m[i] = select(first, p_T[i], contact_point_W_m[i]);
      }
      contact |= first;
      const M peak = f > peak_force_N;
      peak_force_N = select(peak, f, peak_force_N);
      peak_force_time_s = select(peak, t, peak_force_time_s);
      force_overshoot_N = select(peak, e, force_overshoot_N);
    } else {
      // The same rules with branches: one episode's updates are rarely taken.
      if (contact) [[likely]] {
        if (t <= impact_end_s && f > impact_peak_N) {
          impact_peak_N = f;
          impact_peak_time_s = t;
        }
        force_error_zero_crossings += e * last_error_N < 0.0;
        last_error_N = e != 0.0 ? e : last_error_N;
      } else if (now_touching) {
        contact = true;
        contact_time_s = t;
        impact_end_s = t + impact_window_s;
        impact_peak_N = f;
        impact_peak_time_s = t;
        last_error_N = e;
        for (int i = 0; i < 3; ++i) contact_point_W_m[i] = p_T[i];
      }
      if (f > peak_force_N) {
        peak_force_N = f;
        peak_force_time_s = t;
        force_overshoot_N = e;
      }
    }
    // Along the surface: the parts of the displacement from the first contact point and of the
    // velocity normal to g. A vertical g needs only x and y (the general form gives the same
    // squares: its products with g's zeros are zeros).
    const L d[3] = {p_T[0] - contact_point_W_m[0], p_T[1] - contact_point_W_m[1],
                    p_T[2] - contact_point_W_m[2]};
    L drift_sq = d[0] * d[0] + d[1] * d[1];
    L slip_sq = v_T[0] * v_T[0] + v_T[1] * v_T[1];
    if constexpr (!kPlainCeiling) {
      if (any(tilted_surface)) [[unlikely]] {
        L d_t[3], v_t[3];
        tangential_part(into_surface_W, d, d_t);
        tangential_part(into_surface_W, v_T, v_t);
        drift_sq = dot3(d_t, d_t);
        slip_sq = dot3(v_t, v_t);
      }
    }
    drift_sq_m2 = select(now_touching & (drift_sq > drift_sq_m2), drift_sq, drift_sq_m2);
    count_where(slip_ticks, now_touching & (slip_sq > slip_speed_sq));
    if constexpr (!kPlainCeiling) {
      if (any(has_planes)) [[unlikely]] {
        for (std::size_t i = 0; i < kMaxPlanes; ++i) {
          const L& f_i = k.contact.planes_normal_force_N[i];
          const L& d_i = k.contact.planes_penetration_m[i];
          plane_peak_N[i] = select(has_planes & (plane_peak_N[i] < f_i), f_i, plane_peak_N[i]);
          plane_penetration_m[i] =
              select(has_planes & (plane_penetration_m[i] < d_i), d_i, plane_penetration_m[i]);
        }
      }
    }
    // Settling: the time of the first tick of the last stretch in the band.
    const M outside = abs_of(e) > band * abs_of(f_d);
    const M inside = mask_not(outside);
    in_band_since_s = select(inside & mask_not(in_band), t, in_band_since_s);
    in_band = inside;
    count_where(saturated_ticks, k.saturated);
    last_saturated = k.saturated;
    for_each_tick_metric([&](auto i, const auto& m) __attribute__((always_inline)) {
      m.reduction.add(tick[i], m.signal(k));
    });
    return outside;
  }

  /// f(a.x, b.x) for every number x of LaneMetrics a and b (of any lane types): the one list
  /// of the fields, for moving a lane in and out. Inline, with its lambdas: a whole run's
  /// on_end reads its lanes through it, and a call would hold the every-tick part in memory
  /// for the whole loop (+4.9 % of a lone run's instructions, callgrind, GCC 12).
  template <class A, class B, class F>
  [[gnu::always_inline]] static void each_field(A& a, B& b, F&& f) {
    f(a.band, b.band);
    f(a.impact_window_s, b.impact_window_s);
    f(a.contact, b.contact);
    f(a.touching, b.touching);
    f(a.force_task, b.force_task);
    f(a.in_band, b.in_band);
    f(a.last_saturated, b.last_saturated);
    f(a.contact_time_s, b.contact_time_s);
    f(a.impact_end_s, b.impact_end_s);
    f(a.impact_peak_N, b.impact_peak_N);
    f(a.impact_peak_time_s, b.impact_peak_time_s);
    f(a.last_error_N, b.last_error_N);
    f(a.in_band_since_s, b.in_band_since_s);
    f(a.peak_force_N, b.peak_force_N);
    f(a.peak_force_time_s, b.peak_force_time_s);
    f(a.force_overshoot_N, b.force_overshoot_N);
    for (std::size_t k = 0; k < kTickMetricCount; ++k) f(a.tick[k], b.tick[k]);
    f(a.contact_losses, b.contact_losses);
    f(a.force_error_zero_crossings, b.force_error_zero_crossings);
    f(a.saturated_ticks, b.saturated_ticks);
    for (int i = 0; i < 3; ++i) {
      f(a.into_surface_W[i], b.into_surface_W[i]);
      f(a.tool_B_m[i], b.tool_B_m[i]);
      f(a.contact_point_W_m[i], b.contact_point_W_m[i]);
    }
    f(a.tool_offset, b.tool_offset);
    f(a.tilted_surface, b.tilted_surface);
    f(a.has_planes, b.has_planes);
    f(a.slip_speed_sq, b.slip_speed_sq);
    f(a.drift_sq_m2, b.drift_sq_m2);
    f(a.slip_ticks, b.slip_ticks);
    for (std::size_t i = 0; i < kMaxPlanes; ++i) {
      f(a.plane_peak_N[i], b.plane_peak_N[i]);
      f(a.plane_penetration_m[i], b.plane_penetration_m[i]);
    }
  }

  /// Lane i set to one episode's values (a lane restarting, or a tick added to it alone).
  void set_lane_to(std::size_t i, const LaneMetrics<double>& s) {
    if constexpr (kIsLanes<L>) {
      each_field(*this, s, [i](auto& lanes, const auto& one) __attribute__((always_inline)) {
        if constexpr (std::is_same_v<std::remove_cvref_t<decltype(one)>, bool>) {
          lanes[i] = one ? -1 : 0;  // a mask's lane: all ones where it holds
        } else {
          lanes[i] = one;
        }
      });
    } else {
      (void)i;
      *this = s;
    }
  }

  /// Lane i's values.
  LaneMetrics<double> lane(std::size_t i) const {
    LaneMetrics<double> s;
    each_field(s, *this, [i](auto& one, const auto& lanes) __attribute__((always_inline)) {
      using One = std::remove_cvref_t<decltype(one)>;
      if constexpr (std::is_same_v<One, bool>) {
        one = lane_value(lanes, i) != 0;
      } else {
        one = static_cast<One>(lane_value(lanes, i));
      }
    });
    return s;
  }
};
#if defined(__clang__)
#pragma clang diagnostic pop
#endif

/// The metrics of one run beyond LaneMetrics: the windows at the end of the run and the summary.
/// The oscillation rule's windows are fixed from the duration, so that it needs two running
/// maxima and two crossing counters.
class MetricsAccumulator {
 public:
  /// `planes`: how many further planes the scenario has (environment.planes).
  MetricsAccumulator(const MetricsParams& p, double duration_s, double physics_dt_s,
                     std::size_t planes = 0)
      : final_window_start_s_(duration_s - p.final_window_s),
        altitude_band_m_(p.altitude_band_m),
        drift_limit_m_(p.drift_limit_m),
        physics_dt_s_(physics_dt_s),
        planes_(std::min(planes, kMaxPlanes)) {
    // Not judged when the run is shorter than both windows.
    const double w = p.oscillation_window_s;
    judged_ = duration_s >= 2.0 * w;
    previous_window_start_s_ = judged_ ? duration_s - 2.0 * w : kNever;
    last_window_start_s_ = judged_ ? duration_s - w : kNever;
    end_windows_start_s_ = std::min(final_window_start_s_, previous_window_start_s_);
  }

  /// The earlier of the final and oscillation windows: add_end_windows from this time on.
  double end_windows_start_s() const { return end_windows_start_s_; }

  /// A tick at t >= end_windows_start_s(): f, its error e = f - f_d, whether it is outside the
  /// force band, whether first contact has been (at this tick or before) and its time, and the
  /// altitude error z_ref - z.
  void add_end_windows(double t, double f, double e, bool outside, bool contact,
                       double contact_time_s, double e_z) {
    if (t >= final_window_start_s_) {
      final_force_sum_ += f;
      final_error_square_sum_ += e * e;
      ++final_count_;
    }
    if (t >= previous_window_start_s_) {
      const bool in_last = t >= last_window_start_s_;
      // The force is judged only with contact before both windows.
      if (contact && contact_time_s < previous_window_start_s_) {
        force_.add(in_last, std::abs(e), (e > 0.0) - (e < 0.0), outside);
      }
      const double abs_z = std::abs(e_z);
      altitude_.add(in_last, abs_z, (e_z > 0.0) - (e_z < 0.0), abs_z > altitude_band_m_);
    }
  }

  /// The summary after `physics_steps` RK4 steps, with the lane's every-tick part `h`.
  /// `completed`: the run reached its duration (its last tick starts no step, so its command
  /// counts for no saturation time); else it diverged, and the caller sets the status and the
  /// divergence.
  [[gnu::noinline]] RunSummary finish(long long physics_steps, bool completed,
                                      const LaneMetrics<double>& h) const {
    RunSummary r;
    r.physics_steps = physics_steps;
    if (h.contact) {
      r.contact_time_s = h.contact_time_s;
      r.impact_peak_force_N = h.impact_peak_N;
      r.impact_peak_time_s = h.impact_peak_time_s;
    }
    r.peak_force_N = h.peak_force_N;
    r.peak_force_time_s = h.peak_force_time_s;
    r.force_overshoot_N = h.force_overshoot_N;
    r.contact_losses = h.contact_losses;
    r.force_error_zero_crossings = h.force_error_zero_crossings;
    // An oscillating run may end while it passes through the band, and a diverged one ends
    // early: neither has settled.
    const bool oscillates = oscillating(h);
    if (h.in_band && completed && !oscillates) {
      r.force_settling_time_from_start_s = h.in_band_since_s;
      if (r.contact_time_s) r.force_settling_after_contact_s = h.in_band_since_s - *r.contact_time_s;
    }
    if (final_count_ > 0) {
      r.final_force_N = final_force_sum_ / double(final_count_);
      r.force_rms_error_N = std::sqrt(final_error_square_sum_ / double(final_count_));
    }
    const long long saturated_steps = h.saturated_ticks - (completed && h.last_saturated ? 1 : 0);
    r.rotor_saturation_s = double(saturated_steps) * physics_dt_s_;
    // The ticks observed: 0 to physics_steps when completed, else those before the divergence.
    const long long ticks = physics_steps + (completed ? 1 : 0);
    for_each_tick_metric([&](auto i, const auto& m) {
      const double v = m.reduction.result(h.tick[i], ticks);
      r.*m.field = m.then != nullptr ? m.then(v) : v;
    });
    if (h.contact) r.tool_lateral_drift_m = std::sqrt(h.drift_sq_m2);
    r.slip_time_s = double(h.slip_ticks) * physics_dt_s_;
    for (std::size_t i = 0; i < planes_; ++i) {
      r.plane_peak_force_N[i] = h.plane_peak_N[i];
      r.plane_max_penetration_m[i] = h.plane_penetration_m[i];
    }
    if (h.force_task && !h.contact) {
      r.status = EpisodeStatus::kNoContact;
    } else if (oscillates) {
      r.status = EpisodeStatus::kUnstable;
    } else if (r.tool_lateral_drift_m && *r.tool_lateral_drift_m > drift_limit_m_) {
      r.status = EpisodeStatus::kDrifted;
    }
    return r;
  }

 private:
  static constexpr double kNever = std::numeric_limits<double>::infinity();

  /// One error signal over the two windows: max |e| in each, sign changes in the last.
  struct WindowedError {
    double previous_max = 0.0;  ///< over [T - 2W, T - W)
    double last_max = 0.0;      ///< over [T - W, T]
    long long last_crossings = 0;
    int last_sign = 0;
    bool outside_band = false;  ///< some tick of the last window outside the band

    void add(bool in_last, double abs_e, int sign, bool outside) {
      if (!in_last) {
        previous_max = std::max(previous_max, abs_e);
        return;
      }
      last_max = std::max(last_max, abs_e);
      outside_band |= outside;
      if (sign != 0) {
        last_crossings += sign == -last_sign;
        last_sign = sign;
      }
    }
    /// At least two sign changes, an envelope that does not decay (>= 90 % of the previous
    /// window's), and outside the band.
    bool oscillating() const {
      return last_crossings >= 2 && last_max >= 0.9 * previous_max && outside_band;
    }
  };

  bool contact_before_windows(const LaneMetrics<double>& h) const {
    return h.contact && h.contact_time_s < previous_window_start_s_;
  }

  bool oscillating(const LaneMetrics<double>& h) const {
    if (!judged_) return false;
    const bool force = h.force_task && contact_before_windows(h) && force_.oscillating();
    return force || altitude_.oscillating();
  }

  double final_window_start_s_;
  double altitude_band_m_;
  double drift_limit_m_;
  double physics_dt_s_;
  std::size_t planes_;
  bool judged_ = false;
  double previous_window_start_s_ = kNever;
  double last_window_start_s_ = kNever;
  double end_windows_start_s_ = kNever;  ///< the earlier of the final and oscillation windows
  double final_force_sum_ = 0.0;
  double final_error_square_sum_ = 0.0;
  long long final_count_ = 0;
  WindowedError force_;
  WindowedError altitude_;
};

}  // namespace episode
}  // namespace quadforce
