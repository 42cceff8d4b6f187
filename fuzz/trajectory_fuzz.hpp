// The body of the trajectory readers' harnesses (trajectory_csv_fuzzer.cpp and
// trajectory_npy_fuzzer.cpp), and of their corpus replay in tests/fuzz: a table the parser
// accepts holds whole rows of finite numbers; TrajectoryTable::check against paper-force (the
// core columns) or press-offset-tool (with every further group: position references, friction,
// a plane), whichever has the table's layout, then refuses it (std::invalid_argument) or it
// turns into an MCAP log and a viewer page without a sanitizer report (the float-to-integer log
// times and the float32 plot samples among them).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/files.hpp"
#include "quadforce/io/run_files.hpp"
#include "quadforce/io/run_mcap.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/view/run_view.hpp"

namespace quadforce::fuzz {

/// A promise of the reader that does not hold: a bug.
class BrokenPromise : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Returns normally, or throws io::FileReadError (the parser's documented error) or
/// std::invalid_argument (check's); a broken promise is a BrokenPromise.
template <class Parse>
void trajectory_reader_body(const std::string& bytes, Parse&& parse) {
  static const Scenario kPaper =
      io::load_scenario(*io::builtin_source("paper-force"), {"duration=2"});
  static const Scenario kOffset =
      io::load_scenario(*io::builtin_source("press-offset-tool"), {"duration=2"});
  const io::TrajectoryTable t = parse(bytes, std::string("fuzz"));
  if (t.values.size() != t.rows * t.columns() || t.columns() != t.layout.column_count()) {
    throw BrokenPromise("accepted a table that is not whole rows");
  }
  for (const double v : t.values) {
    if (!std::isfinite(v)) throw BrokenPromise("accepted a number that is not finite");
  }
  const Scenario& s = t.layout == io::trajectory_layout(kOffset) ? kOffset : kPaper;
  t.check(s);
  io::run_to_mcap(s, t, "fuzz");
  view::run_to_view(s, t, {}, "fuzz");
}

}  // namespace quadforce::fuzz
