// Open-loop rotor inputs for `quadforce replay`: a CSV with the header t,F_F,F_B,F_R,F_L
// (s, N), each row held until the next row's time.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "quadforce/control/rotor_replay.hpp"

namespace quadforce::io {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses the table; `origin` names it in messages. Errors name the line.
std::vector<RotorInputRow> parse_rotor_inputs(const std::string& text, const std::string& origin);

/// Reads and parses a file.
std::vector<RotorInputRow> read_rotor_inputs(const std::string& path);

}  // namespace quadforce::io
