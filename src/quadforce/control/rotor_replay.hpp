// Open-loop replay of a recorded rotor input table: a Controller that commands, from each row's
// time on, that row's rotor thrusts. No feedback; the trajectory's U is the wrench those thrusts
// produce (the simulator forms it), z_c = 0 and z_cmd = z_ref.
#pragma once

#include <cstddef>
#include <vector>

#include "quadforce/control/controller.hpp"
#include "quadforce/model/math.hpp"

namespace quadforce {

/// One row of an open-loop rotor input table: from t_s on, the rotors are commanded
/// rotor_forces_N = [F_F, F_B, F_R, F_L] (N).
struct RotorInputRow {
  double t_s = 0.0;
  Vec4 rotor_forces_N = Vec4::Zero();
};

class RotorReplayController final : public Controller {
 public:
  /// rows: non-empty, first at t = 0, strictly increasing times (std::invalid_argument otherwise).
  explicit RotorReplayController(std::vector<RotorInputRow> rows);
  void reset() noexcept override { next_row_ = 0; }
  void update(const ControllerInput& in, double dt_s, ControllerOutput& out) noexcept override;

 private:
  std::vector<RotorInputRow> rows_;
  std::size_t next_row_ = 0;
};

}  // namespace quadforce
