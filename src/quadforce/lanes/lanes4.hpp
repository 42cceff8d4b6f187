// Lanes: several independent episodes' numbers in one SIMD register, so that one instruction
// advances all of them. The laws are templates on a number type T (model/number.hpp), either
// double (one episode) or Lanes4 (four). Private to the library: this header is not installed,
// and no public header includes it (a vector type's ABI depends on the build's -m flags).
#pragma once

#include <array>
#include <cstring>
#include <type_traits>

#include "quadforce/model/number.hpp"

namespace quadforce {

/// Four doubles, one per episode, as a GCC/Clang vector (the compiler maps it to AVX or to two
/// SSE2 registers). A compiler builtin rather than Eigen: kernels on it are compiled once per
/// instruction set (target_clones), and builtin vectors bring no shared inline functions whose
/// copies could mix instruction sets at link time.
using Lanes4 = double __attribute__((vector_size(4 * sizeof(double))));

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

/// How many numbers S<T> holds, for a struct template made of T's only (checked): what
/// gather_lanes, scatter_lane and one_lane move between lanes and episodes.
template <template <class> class S>
constexpr std::size_t numbers_in() {
  constexpr std::size_t n = sizeof(S<double>) / sizeof(double);
  static_assert(std::is_trivially_copyable_v<S<double>> && std::is_trivially_copyable_v<S<Lanes4>>);
  static_assert(sizeof(S<double>) == n * sizeof(double) && sizeof(S<Lanes4>) == n * sizeof(Lanes4),
                "S<T> must hold only T");
  return n;
}

/// The lane form of numbers held in a struct template S made only of T (nested structs and
/// arrays of T, such as PlantCoefficients): lane i of every number is scalars[i]'s. S<double>
/// and S<Lanes4> then list the same numbers in the same order (numbers_in checks it).
template <template <class> class S>
S<Lanes4> gather_lanes(const std::array<const S<double>*, kLaneCount>& scalars) {
  constexpr std::size_t n = numbers_in<S>();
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

/// The inverse of gather_lanes for one lane: lane `lane` of every number of `lanes` becomes
/// scalar's (an episode of a batch restarting with parameters of its own).
template <template <class> class S>
void scatter_lane(S<Lanes4>& lanes, std::size_t lane, const S<double>& scalar) {
  constexpr std::size_t n = numbers_in<S>();
  std::array<double, n> one;
  std::memcpy(one.data(), &scalar, sizeof(one));
  std::array<Lanes4, n> numbers;
  std::memcpy(numbers.data(), &lanes, sizeof(lanes));
  for (std::size_t j = 0; j < n; ++j) numbers[j][lane] = one[j];
  std::memcpy(&lanes, numbers.data(), sizeof(lanes));
}

/// Lane `lane` of every number of `lanes`, as one episode's S<double>: scatter_lane's inverse
/// (one lane of a batch, for its trajectory). For one episode, the episode's own.
template <template <class> class S>
S<double> one_lane(const S<Lanes4>& lanes, std::size_t lane) {
  constexpr std::size_t n = numbers_in<S>();
  std::array<Lanes4, n> numbers;
  std::memcpy(numbers.data(), &lanes, sizeof(lanes));
  std::array<double, n> one;
  for (std::size_t j = 0; j < n; ++j) one[j] = numbers[j][lane];
  S<double> scalar;
  std::memcpy(&scalar, one.data(), sizeof(one));
  return scalar;
}
template <template <class> class S>
const S<double>& one_lane(const S<double>& one, std::size_t) {
  return one;
}

/// Lane `lane` of every element of `lanes`, a struct made only of Lanes4 and Mask<Lanes4>
/// (64-bit elements, four per element), set to all-zero bits: 0.0, or false. A controller
/// memory's lane at its reset, where the scalar memory value-initialised is all zeros.
template <class S>
void zero_lane(S& lanes, std::size_t lane) {
  static_assert(std::is_trivially_copyable_v<S> && sizeof(S) % sizeof(Lanes4) == 0);
  auto* bytes = reinterpret_cast<unsigned char*>(&lanes);
  for (std::size_t j = 0; j < sizeof(S) / sizeof(Lanes4); ++j) {
    std::memset(bytes + j * sizeof(Lanes4) + lane * sizeof(double), 0, sizeof(double));
  }
}

/// Lane `lane` of every element of `to` set to `from`'s (S as in zero_lane).
template <class S>
void copy_lane(S& to, const S& from, std::size_t lane) {
  static_assert(std::is_trivially_copyable_v<S> && sizeof(S) % sizeof(Lanes4) == 0);
  auto* out = reinterpret_cast<unsigned char*>(&to);
  const auto* in = reinterpret_cast<const unsigned char*>(&from);
  for (std::size_t j = 0; j < sizeof(S) / sizeof(Lanes4); ++j) {
    const std::size_t at = j * sizeof(Lanes4) + lane * sizeof(double);
    std::memcpy(out + at, in + at, sizeof(double));
  }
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
