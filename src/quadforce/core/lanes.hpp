// Lanes: several independent episodes' numbers in one SIMD register, so that one instruction
// advances all of them. The physics kernels are templates on a number type T, either double
// (one episode) or Lanes4 (four), so that one code path serves both.
#pragma once

#include <algorithm>
#include <type_traits>
#include <utility>

namespace quadforce {

/// Four doubles, one per episode, as a GCC/Clang vector (the compiler maps it to AVX or to two
/// SSE2 registers). A compiler builtin rather than Eigen: kernels on it are compiled once per
/// instruction set (target_clones), and builtin vectors bring no shared inline functions whose
/// copies could mix instruction sets at link time.
using Lanes4 = double __attribute__((vector_size(4 * sizeof(double))));
inline constexpr int kLaneCount = 4;

template <class T>
inline constexpr bool kIsLanes = !std::is_same_v<T, double>;

/// x in every lane.
template <class T>
[[gnu::always_inline]] inline T broadcast(double x) {
  if constexpr (kIsLanes<T>) {
    return T{} + x;
  } else {
    return x;
  }
}

/// Whether a comparison (or the & of comparisons) holds in any lane; for double, whether it
/// holds.
template <class M>
[[gnu::always_inline]] inline bool any(M m) {
  if constexpr (std::is_arithmetic_v<M>) {
    return m != 0;
  } else {
    for (int i = 0; i < kLaneCount; ++i) {
      if (m[i] != 0) return true;
    }
    return false;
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
    for (int i = 0; i < kLaneCount; ++i) {
      if (m[i] == 0) return false;
    }
    return true;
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
    T y;
    for (int i = 0; i < kLaneCount; ++i) y[i] = f(x[i]);
    return y;
  } else {
    return f(x);
  }
}

}  // namespace quadforce
