// Operations on a number type T that is either double (one episode) or a SIMD vector of
// kLaneCount doubles (several episodes at once; the vector type itself is private to the lanes
// machinery, src/quadforce/lanes/lanes4.hpp). The laws of model/ and control/ are templates on T
// written with these, so that one code path serves one episode and a batch. Nothing here names
// a vector type or a compiler vector attribute: the header is safe in any build.
#pragma once

#include <algorithm>
#include <cstddef>
#include <type_traits>
#include <utility>

namespace quadforce {

/// How many episodes a batch of lanes carries (CompiledLaw::simulate_lanes, engine/compiled_law.hpp).
inline constexpr int kLaneCount = 4;

template <class T>
inline constexpr bool kIsLanes = !std::is_same_v<T, double>;

/// How many episodes a T carries: kLaneCount for Lanes4, 1 for double.
template <class T>
inline constexpr std::size_t kLanesOf = kIsLanes<T> ? kLaneCount : 1;

/// Lane i of a number or mask v; for a scalar (double or bool), v itself.
template <class V>
[[gnu::always_inline]] inline auto lane_value(const V& v, std::size_t i) {
  if constexpr (std::is_arithmetic_v<V>) {
    (void)i;
    return v;
  } else {
    return v[i];
  }
}

/// Sets lane i of v to x; for a scalar, v itself.
template <class V>
[[gnu::always_inline]] inline void set_lane(V& v, std::size_t i, double x) {
  if constexpr (std::is_arithmetic_v<V>) {
    (void)i;
    v = x;
  } else {
    v[i] = x;
  }
}

/// x in every lane.
template <class T>
[[gnu::always_inline]] inline T broadcast(double x) {
  if constexpr (kIsLanes<T>) {
    return T{} + x;
  } else {
    return x;
  }
}

/// x as a T: a double in every lane, or a T itself (a time per lane, say).
template <class T, class X>
[[gnu::always_inline]] inline T as_lanes(const X& x) {
  if constexpr (std::is_same_v<X, T>) {
    return x;
  } else {
    return broadcast<T>(x);
  }
}

/// Whether a comparison (or the & of comparisons) holds in any lane; for double, whether it
/// holds. The lanes are or-ed, without a branch per lane: a loop that returned at the first
/// lane set took a test and a jump per lane, and the engine asks this of masks that are mostly
/// clear (callgrind: 5.8 % of 4 lanes' instructions).
template <class M>
[[gnu::always_inline]] inline bool any(M m) {
  if constexpr (std::is_arithmetic_v<M>) {
    return m != 0;
  } else {
    auto bits = m[0];
    for (int i = 1; i < kLaneCount; ++i) bits |= m[i];
    return bits != 0;
  }
}

/// What a comparison of two T gives: bool for double, a vector of 64-bit integers (all ones
/// where it holds) for lanes.
template <class T>
using Mask = decltype(std::declval<T>() < std::declval<T>());

/// a where m holds, else b, lane by lane (GCC's ?: on vectors selects per lane).
template <class M, class T>
[[gnu::always_inline]] inline T select(const M& m, const T& a, const T& b) {
  return m ? a : b;
}

/// Whether m holds in every lane.
template <class M>
[[gnu::always_inline]] inline bool all(M m) {
  if constexpr (std::is_arithmetic_v<M>) {
    return m != 0;
  } else {
    return !any(m == 0);  // no lane clear; without a branch per lane, as any
  }
}

/// std::clamp(v, lo, hi) lane by lane, with its exact choices: lo if v < lo, else hi if
/// hi < v, else v (a NaN v stays NaN).
template <class T>
[[gnu::always_inline]] inline T clamp_lanes(const T& v, const T& lo, const T& hi) {
  if constexpr (kIsLanes<T>) {
    return v < lo ? lo : (hi < v ? hi : v);
  } else {
    return std::clamp(v, lo, hi);
  }
}

/// f applied lane by lane (for double: f(x)); for library functions with no lane form, such as
/// std::tanh, whose exact results the lanes must reproduce.
template <class T, class F>
[[gnu::always_inline]] inline T per_lane(const T& x, F f) {
  if constexpr (kIsLanes<T>) {
    T y = x;  // every lane is then overwritten
    for (int i = 0; i < kLaneCount; ++i) y[i] = f(x[i]);
    return y;
  } else {
    return f(x);
  }
}

}  // namespace quadforce
