#include "quadforce/control/commander.hpp"

#include <algorithm>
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

void ReferenceTracker::refresh(double t_s) {
  all_from_s_ = -kNever;
  all_until_s_ = kNever;
  ramp_count_ = 0;
  for (std::size_t i = 0; i < kSchedules; ++i) {
    Held& h = held_[i];
    if (!(t_s >= h.from_s && t_s < h.until_s)) {
      const Schedule& s = schedule(i);
      value(i) = s.at(t_s, h.passed);
      const std::optional<Schedule::Ramp> ramp = s.ramp_at(t_s, h.passed);
      h.ramping = ramp.has_value();
      if (ramp) h.ramp = *ramp;
      h.from_s = t_s;
      h.until_s = ramp ? ramp->end_s() : s.held_until(t_s, h.passed);
    } else if (h.ramping) {
      value(i) = h.ramp.value_at(t_s);
    }
    if (h.ramping) ramping_[ramp_count_++] = i;
    all_from_s_ = std::max(all_from_s_, h.from_s);
    all_until_s_ = std::min(all_until_s_, h.until_s);
  }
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

ClosedLoopStructure closed_loop_structure(const Scenario& scenario) {
  const ForceControlParams& f = scenario.force_control;
  return {{f.mode, f.correction_sign, f.engage}, scenario.gains.derivative};
}

ClosedLoopCommander::ClosedLoopCommander(const Scenario& scenario)
    : references_(scenario.references) {
  // The controllers' constructors check their parameters and precompute their numbers.
  const ForceController force(scenario.force_control, scenario.time.control_dt_s);
  const FlightController flight(scenario.gains, controller_model(scenario.plant));
  coefficients_ = {force.coefficients(), flight.coefficients()};
  structure_ = closed_loop_structure(scenario);
}

void ClosedLoopCommander::reset() {
  references_.reset();
  memory_ = {};
}

void ClosedLoopCommander::update(const ControlInputs& in, double dt_s, ControlOutputs& out) {
  const ReferencesAt& references = references_.at(in.t_s);
  out.scheduled = references.flight;
  out.f_desired_N = references.force_N;
  const FlightMeasurement& m = in.flight;
  const FlightReference& r = out.scheduled;
  const FlightSignals<double> s{r.z_m,
                                r.roll_rad,
                                r.pitch_rad,
                                r.yaw_rad,
                                m.z_m,
                                m.z_rate_m_s,
                                m.euler.roll_rad,
                                m.euler.pitch_rad,
                                m.euler.yaw_rad,
                                m.euler_rates_rad_s.x(),
                                m.euler_rates_rad_s.y(),
                                m.euler_rates_rad_s.z(),
                                m.cos_roll_cos_pitch};
  const ClosedLoopOutput<double> o = closed_loop_law(coefficients_, structure_, memory_, in.t_s,
                                                     s, in.f_measured_N, out.f_desired_N, dt_s);
  out.z_c_m = o.force.z_c_m;
  out.z_cmd_m = o.force.z_cmd_m;
  out.force_control_engaged = o.force.engaged;
  const FlightLawOutput<double>& f = o.flight;
  out.U = Vec4(f.U[0], f.U[1], f.U[2], f.U[3]);
  out.rotor_command_N =
      Vec4(f.rotor_forces_N[0], f.rotor_forces_N[1], f.rotor_forces_N[2], f.rotor_forces_N[3]);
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
