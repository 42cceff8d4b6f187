// Bounds on what quadforce reads, so that no input file can exhaust memory or the stack, and
// the bounded, escaped echo of input text in messages. Every value and its reason is listed in
// docs/scenario-format.md#limits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace quadforce::io {

/// Largest scenario or sweep file: 1 MiB, some 200 times the largest built-in scenario (5 KB
/// with its comments); a schedule of 10 000 changes still fits.
inline constexpr std::uint64_t kMaxYamlFileBytes = std::uint64_t{1} << 20;

/// Largest rotor-input CSV for `replay`: 256 MiB, an hour of 1 kHz rotor commands written with
/// full precision (about 180 MB); its rows take less memory again than its text.
inline constexpr std::uint64_t kMaxCsvFileBytes = std::uint64_t{256} << 20;

/// Deepest nesting of mappings and lists in a YAML text, the top-level mapping included. A
/// scenario needs 5 (the top level, references, z, changes, a change), a sweep file 6;
/// yaml-cpp's own guard stops at a few hundred levels, with the message "bad file".
inline constexpr int kMaxYamlDepth = 32;

/// Most YAML nodes (keys, values and list items, an alias counted as what it repeats) in one
/// text. yaml-cpp takes about 480 bytes per node, so this bounds a parsed tree to about 50 MB;
/// a scenario has about 150 nodes, a schedule change 7.
inline constexpr std::uint64_t kMaxYamlNodes = 100'000;

/// How much of an input value a message quotes.
inline constexpr std::size_t kMaxEchoedBytes = 60;
/// How much of a whole option (`--set key=value`, `--param key=SPEC`) a message quotes: more
/// than of a value, as the option names the origin of the error.
inline constexpr std::size_t kMaxEchoedOptionBytes = 200;

/// `text` as a message shows it: bytes outside printable ASCII escaped (\t, \r, \n, \xNN, so
/// that a BOM or a control character is visible and none reaches the terminal raw), and past
/// `max_bytes` cut, with "... (N bytes)" saying how long the whole was.
std::string echoed(std::string_view text, std::size_t max_bytes = kMaxEchoedBytes);
/// echoed() of a whole option.
inline std::string echoed_option(std::string_view text) {
  return echoed(text, kMaxEchoedOptionBytes);
}

}  // namespace quadforce::io
