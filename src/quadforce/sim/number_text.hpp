// Numbers in messages: the shortest text that reads back to the same double, as the scenario
// reader prints the values it refuses. One rule for every message of the core.
#pragma once

#include <charconv>
#include <string>

namespace quadforce {

/// x in the shortest form that reads back ("?" if it cannot be written, which to_chars never
/// does into 32 characters).
inline std::string number_text(double x) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, x);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

}  // namespace quadforce
