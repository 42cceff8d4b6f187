// Lanes: several independent episodes' numbers in one SIMD register, so that one instruction
// advances all of them. The physics kernels are templates on a number type T, either double
// (one episode) or Lanes4 (four), so that one code path serves both.
#pragma once

#include <type_traits>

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
