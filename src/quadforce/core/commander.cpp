#include "quadforce/core/commander.hpp"

#include <stdexcept>
#include <utility>

namespace quadforce {

FlightReference scheduled_reference(const References& references, double t_s) {
  FlightReference r;
  r.z_m = references.z_m(t_s);
  r.roll_rad = references.roll_rad(t_s);
  r.pitch_rad = references.pitch_rad(t_s);
  r.yaw_rad = references.yaw_rad(t_s);
  return r;
}

FlightReference ReferenceTracker::flight(double t_s) {
  FlightReference r;
  r.z_m = references_.z_m.at(t_s, passed_[0]);
  r.roll_rad = references_.roll_rad.at(t_s, passed_[1]);
  r.pitch_rad = references_.pitch_rad.at(t_s, passed_[2]);
  r.yaw_rad = references_.yaw_rad.at(t_s, passed_[3]);
  return r;
}

namespace {

FlightControllerModel controller_model(const PlantModel& plant) {
  FlightControllerModel m;
  m.mass_kg = plant.vehicle.mass_kg;
  m.gravity_m_s2 = plant.gravity_m_s2;
  m.arm_length_m = plant.vehicle.arm_length_m;
  m.yaw_moment_coefficient_m = plant.vehicle.yaw_moment_coefficient_m;
  return m;
}

}  // namespace

ClosedLoopCommander::ClosedLoopCommander(const Scenario& scenario)
    : references_(scenario.references),
      flight_(scenario.gains, controller_model(scenario.plant)),
      force_(scenario.force_control, scenario.time.control_dt_s) {}

void ClosedLoopCommander::reset() {
  references_.reset();
  flight_.reset();
  force_.reset();
}

void ClosedLoopCommander::update(const ControlInputs& in, double dt_s, ControlOutputs& out) {
  out.scheduled = references_.flight(in.t_s);
  out.f_desired_N = references_.force_N(in.t_s);
  const ForceControlOutput f = force_.update(in.t_s, out.scheduled.z_m, in.f_measured_N,
                                             out.f_desired_N);
  out.z_c_m = f.z_c_m;
  out.z_cmd_m = f.z_cmd_m;
  out.force_control_engaged = f.engaged;

  FlightReference tracked = out.scheduled;
  tracked.z_m = f.z_cmd_m;  // eq. (12): z'_d = z_d + z_c
  const FlightCommand c = flight_.update(tracked, in.flight, dt_s);
  out.U = c.U;
  out.rotor_command_N = c.rotor_forces_N;
}

OpenLoopCommander::OpenLoopCommander(std::vector<RotorInputRow> rows, const Scenario& scenario)
    : rows_(std::move(rows)),
      references_(scenario.references),
      mixer_(scenario.plant.vehicle.arm_length_m, scenario.plant.vehicle.yaw_moment_coefficient_m) {
  if (rows_.empty()) throw std::invalid_argument("OpenLoopCommander: no input rows");
  if (rows_.front().t_s != 0.0) throw std::invalid_argument("OpenLoopCommander: first row not at t = 0");
  for (std::size_t i = 1; i < rows_.size(); ++i) {
    if (!(rows_[i].t_s > rows_[i - 1].t_s)) {
      throw std::invalid_argument("OpenLoopCommander: row times not strictly increasing");
    }
  }
}

void OpenLoopCommander::update(const ControlInputs& in, double /*dt_s*/, ControlOutputs& out) {
  // Rows are consumed in time order; control updates come at increasing times.
  while (next_row_ + 1 < rows_.size() && rows_[next_row_ + 1].t_s <= in.t_s) ++next_row_;
  out = ControlOutputs{};  // no force loop: z_c = 0, not engaged
  out.scheduled = scheduled_reference(references_, in.t_s);
  out.f_desired_N = references_.force_N(in.t_s);
  out.z_cmd_m = out.scheduled.z_m;
  out.rotor_command_N = rows_[next_row_].rotor_forces_N;
  out.U = mixer_.wrench(out.rotor_command_N);
}

}  // namespace quadforce
