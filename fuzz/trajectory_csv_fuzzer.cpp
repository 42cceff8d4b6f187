// The trajectory.csv reader of `view`, `export` and `run --log` on arbitrary bytes:
// io::parse_trajectory_csv (what read_trajectory_csv runs on a file's bytes), then the
// checks and the conversions of trajectory_fuzz.hpp.
#include <stdexcept>

#include "fuzz_support.hpp"
#include "trajectory_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    quadforce::fuzz::trajectory_reader_body(quadforce::fuzz::text_of(data, size),
                                            quadforce::io::parse_trajectory_csv);
  } catch (const quadforce::fuzz::BrokenPromise& e) {
    quadforce::fuzz::bug(e.what());
  } catch (const quadforce::io::FileReadError&) {
  } catch (const std::invalid_argument&) {
  } catch (...) {
    quadforce::fuzz::undocumented_exception("parse_trajectory_csv");
  }
  return 0;
}
