#include "quadforce/control/rotor_replay.hpp"

#include <stdexcept>
#include <utility>

namespace quadforce {

RotorReplayController::RotorReplayController(std::vector<RotorInputRow> rows)
    : rows_(std::move(rows)) {
  if (rows_.empty()) throw std::invalid_argument("RotorReplayController: no input rows");
  if (rows_.front().t_s != 0.0) {
    throw std::invalid_argument("RotorReplayController: first row not at t = 0");
  }
  for (std::size_t i = 1; i < rows_.size(); ++i) {
    if (!(rows_[i].t_s > rows_[i - 1].t_s)) {
      throw std::invalid_argument("RotorReplayController: row times not strictly increasing");
    }
  }
}

void RotorReplayController::update(const ControllerInput& in, double /*dt_s*/,
                                   ControllerOutput& out) noexcept {
  // Rows are consumed in time order; control updates come at increasing times.
  while (next_row_ + 1 < rows_.size() && rows_[next_row_ + 1].t_s <= in.t_s) ++next_row_;
  for (int i = 0; i < 4; ++i) out.rotor_thrust_N[i] = rows_[next_row_].rotor_forces_N[i];
}

}  // namespace quadforce
