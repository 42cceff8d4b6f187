// Lanes: several independent episodes' numbers in one SIMD register, so that one instruction
// advances all of them. The physics kernels are templates on a number type T, either double
// (one episode) or Lanes4 (four), so that one code path serves both.
#pragma once

#include <algorithm>
#include <array>
#include <cstring>
#include <type_traits>
#include <utility>

namespace quadforce {

/// Four doubles, one per episode, as a GCC/Clang vector (the compiler maps it to AVX or to two
/// SSE2 registers). A compiler builtin rather than Eigen: kernels on it are compiled once per
/// instruction set (target_clones), and builtin vectors bring no shared inline functions whose
/// copies could mix instruction sets at link time.
using Lanes4 = double __attribute__((vector_size(4 * sizeof(double))));
inline constexpr int kLaneCount = 4;

// Marks a function that runs lanes (with every Lanes4 function it calls inlined into it), or
// the loop of a lone episode: on x86-64 it is compiled for AVX2 and for the baseline, and the
// loader picks by the CPU. Plain AVX2, not x86-64-v3: without FMA nothing can be contracted,
// so every lane keeps the bits of a single run. Elsewhere, one copy for the build's own
// instruction set. Not with clang (the sanitizer and fuzz builds): clang 14 cannot clone function
// templates (it rejects some and, for member templates, calls a resolver it never emits), so
// clang builds run the baseline copy only, whose bits are the AVX2 copy's.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define QUADFORCE_LANE_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define QUADFORCE_LANE_CLONES
#endif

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
    T y = x;  // every lane is then overwritten
    for (int i = 0; i < kLaneCount; ++i) y[i] = f(x[i]);
    return y;
  } else {
    return f(x);
  }
}

/// The lane form of numbers held in a struct template S made only of T (nested structs and
/// arrays of T, such as PlantCoefficients): lane i of every number is scalars[i]'s. S<double>
/// and S<Lanes4> then list the same numbers in the same order, which the asserts check.
template <template <class> class S>
S<Lanes4> gather_lanes(const std::array<const S<double>*, kLaneCount>& scalars) {
  constexpr std::size_t n = sizeof(S<double>) / sizeof(double);
  static_assert(std::is_trivially_copyable_v<S<double>> && std::is_trivially_copyable_v<S<Lanes4>>);
  static_assert(sizeof(S<double>) == n * sizeof(double) && sizeof(S<Lanes4>) == n * sizeof(Lanes4),
                "S<T> must hold only T");
  std::array<Lanes4, n> numbers;
  for (std::size_t lane = 0; lane < scalars.size(); ++lane) {
    std::array<double, n> one;
    std::memcpy(one.data(), scalars[lane], sizeof(one));
    for (std::size_t j = 0; j < n; ++j) numbers[j][lane] = one[j];
  }
  S<Lanes4> lanes;
  std::memcpy(&lanes, numbers.data(), sizeof(lanes));
  return lanes;
}

/// gather_lanes of the numbers that each lane's object holds: get(object) gives its S<double>.
/// For T = double, the one object's own numbers.
template <template <class> class S, class T = Lanes4, class Object, class Get>
S<T> gather_lanes(const std::array<Object*, kLanesOf<T>>& objects, Get get) {
  if constexpr (kIsLanes<T>) {
    std::array<const S<double>*, kLaneCount> scalars;
    for (std::size_t lane = 0; lane < objects.size(); ++lane) scalars[lane] = &get(*objects[lane]);
    return gather_lanes<S>(scalars);
  } else {
    return get(*objects[0]);
  }
}

}  // namespace quadforce
