// What every harness shares: the input as text, and the rule that a documented error type is
// a normal outcome while anything else (another exception, a broken promise of the API) is a
// bug, reported and turned into a crash so that libFuzzer keeps the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

namespace quadforce::fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Reports a broken promise and aborts (libFuzzer saves the input as crash-*).
[[noreturn]] inline void bug(const std::string& what) {
  std::fprintf(stderr, "quadforce fuzz: BUG: %s\n", what.c_str());
  std::abort();
}

inline void check(bool ok, const std::string& what) {
  if (!ok) bug(what);
}

/// Inside a catch block: reports the exception being handled as one the API does not document.
[[noreturn]] inline void undocumented_exception(const char* api) {
  try {
    throw;
  } catch (const std::exception& e) {
    bug(std::string(api) + " threw an undocumented " + typeid(e).name() + ": " + e.what());
  } catch (...) {
    bug(std::string(api) + " threw something that is no std::exception");
  }
}

/// Runs `body`; the exception types Allowed... (the API's documented errors) are normal, any
/// other exception is a bug. Returns whether body returned normally.
template <class... Allowed, class Body>
bool expect_only(const char* api, Body&& body) {
  try {
    body();
    return true;
  } catch (const std::exception& e) {
    if ((... || (dynamic_cast<const Allowed*>(&e) != nullptr))) return false;
    undocumented_exception(api);
  } catch (...) {
    undocumented_exception(api);
  }
}

}  // namespace quadforce::fuzz
