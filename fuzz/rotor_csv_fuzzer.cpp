// The rotor-input CSV of `quadforce replay` on arbitrary text: io::parse_rotor_inputs (what
// read_rotor_inputs runs on a file's text) throws io::InputError or gives rows that keep the
// documented rules: at least one, the first at t = 0, times rising, every number finite.
#include <cmath>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "quadforce/io/rotor_inputs_csv.hpp"

using quadforce::fuzz::check;
using quadforce::fuzz::expect_only;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<quadforce::RotorInputRow> rows;
  if (!expect_only<quadforce::io::InputError>("parse_rotor_inputs", [&] {
        rows = quadforce::io::parse_rotor_inputs(quadforce::fuzz::text_of(data, size), "fuzz.csv");
      })) {
    return 0;
  }
  check(!rows.empty() && rows.front().t_s == 0.0, "accepted a table that does not start at t = 0");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    check(std::isfinite(rows[i].t_s) && rows[i].rotor_forces_N.allFinite(),
          "accepted a number that is not finite");
    check(i == 0 || rows[i].t_s > rows[i - 1].t_s, "accepted times that do not rise");
  }
  return 0;
}
