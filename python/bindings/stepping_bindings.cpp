// The cores of quadforce.Simulator (one episode, stepped from Python) and quadforce.VectorEnv
// (many, stepped together): both are an EpisodeBatch (engine/episode_batch.hpp), which runs the
// episodes in SIMD lanes. python/quadforce/stepping.py builds the public classes on them.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <chrono>
#include <limits>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "quadforce/io/files.hpp"
#include "quadforce/io/run_directory.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/summary_json.hpp"
#include "quadforce/io/trajectory_csv.hpp"
#include "quadforce/sim/envelope.hpp"
#include "quadforce/engine/episode_batch.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/sweep/param_spec.hpp"

namespace quadforce::python {

namespace {

/// A numpy copy of n doubles.
py::array_t<double> array_of(const double* v, std::size_t n) {
  py::array_t<double> a(static_cast<py::ssize_t>(n));
  std::copy(v, v + n, a.mutable_data());
  return a;
}

/// The vehicle's state at a tick (quadforce.State): the integrator's state, named.
struct StateValues {
  double p_W_m[3], v_W_m_s[3], q_WB[4], w_B_rad_s[3], rotor_thrust_N[4];
  double roll_rad, pitch_rad, yaw_rad;
};

/// The contact at a tick (quadforce.Contact), the true one.
struct ContactValues {
  double penetration_m, normal_force_N, force_W_N[3], torque_B_Nm[3];
};

StateValues state_of(const EpisodeSignals& s) {
  const ControllerInput& m = s.truth();
  StateValues v{};
  std::copy(m.p_W_m, m.p_W_m + 3, v.p_W_m);
  std::copy(m.v_W_m_s, m.v_W_m_s + 3, v.v_W_m_s);
  std::copy(m.q_WB, m.q_WB + 4, v.q_WB);
  std::copy(m.w_B_rad_s, m.w_B_rad_s + 3, v.w_B_rad_s);
  std::copy(s.rotor_thrust_N, s.rotor_thrust_N + 4, v.rotor_thrust_N);
  v.roll_rad = m.roll_rad;
  v.pitch_rad = m.pitch_rad;
  v.yaw_rad = m.yaw_rad;
  return v;
}

ContactValues contact_of(const EpisodeSignals& s) {
  const ControllerInput& m = s.truth();
  ContactValues c{};
  c.penetration_m = s.penetration_m;
  c.normal_force_N = m.f_contact_N;
  std::copy(m.force_W_N, m.force_W_N + 3, c.force_W_N);
  std::copy(m.torque_B_Nm, m.torque_B_Nm + 3, c.torque_B_Nm);
  return c;
}

const char* end_name(EpisodeEnd e) {
  switch (e) {
    case EpisodeEnd::kRunning: return "running";
    case EpisodeEnd::kDiverged: return "diverged";
    case EpisodeEnd::kDuration: return "duration";
  }
  return "running";
}

BatchAction action_of(const std::string& name) {
  if (name == "rotor_thrusts") return BatchAction::kRotorThrusts;
  if (name == "force_setpoint") return BatchAction::kForceSetpoint;
  throw py::value_error("action: expected 'rotor_thrusts' or 'force_setpoint', got '" + name + "'");
}

/// An EpisodeBatch made from Python: bad scenarios are ScenarioErrors.
std::unique_ptr<EpisodeBatch> make_batch(const std::vector<Scenario>& scenarios, BatchAction action) {
  return scenario_errors([&] { return std::make_unique<EpisodeBatch>(
        scenarios, action, controller_registry().compiled_law(scenarios.front().controller_kind)); });
}

/// Runs f, an io::OutputDir's work, with its OutputError as Python's OSError.
template <class F>
auto os_errors(F&& f) {
  try {
    return f();
  } catch (const io::OutputError& e) {
    PyErr_SetString(PyExc_OSError, e.what());
    throw py::error_already_set();
  }
}

/// The recording of one episode of a batch (record= of quadforce.Simulator and VectorEnv):
/// each of its episodes, from its reset to its end, into DIR/episode-NNNNNN (numbered from 0 in
/// the order they are written) with the files of `quadforce run --out` (trajectory.csv,
/// summary.json, scenario.yaml: io::commit_run), so that `quadforce plot`, `view` and
/// `export` read it. The directory is claimed when the episode starts (a bad or busy DIR fails
/// then, as the CLI's --out does before it simulates); an episode reset before its end, or
/// ended by an action that is not finite, is not written.
class EpisodeRecorder {
 public:
  EpisodeRecorder(std::string dir, std::size_t episode)
      : dir_(std::move(dir)), episode_(episode) {}

  /// The episode starts anew: call before the batch's reset(episode).
  void start(EpisodeBatch& batch, const Scenario& scenario) {
    batch.record(episode_, nullptr);
    out_.reset();
    path_ = dir_ + "/episode-" + six_digits(written_.size());
    out_ = os_errors([&] { return std::make_unique<io::OutputDir>(path_); });
    // Room for its rows (a guess from the duration: more still fit).
    csv_.emplace(static_cast<std::size_t>(scenario.time.duration_s / scenario.time.output_dt_s) + 1,
                 io::trajectory_layout(scenario));
    batch.record(episode_, &*csv_);
  }
  /// After a step: if the episode has ended, writes its directory.
  void finish_if_ended(const EpisodeBatch& batch, double wall_time_s) {
    if (!out_ || batch.end(episode_) == EpisodeEnd::kRunning) return;
    const std::unique_ptr<io::OutputDir> out = std::move(out_);
    os_errors([&] {
      return io::commit_run(*out, batch.scenario(episode_), batch.summary(episode_), wall_time_s,
                            io::OutputFileView{io::kTrajectoryCsvFile, csv_->view()}, {},
                            {io::kTrajectoryNpyFile, io::kMcapFile, io::kViewFile});
    });
    written_.push_back(path_);
  }
  /// The directories written so far, in order.
  const std::vector<std::string>& written() const { return written_; }
  std::size_t episode() const { return episode_; }

 private:
  static std::string six_digits(std::size_t k) {
    std::string digits = std::to_string(k);
    return std::string(digits.size() < 6 ? 6 - digits.size() : 0, '0') + digits;
  }

  std::string dir_;
  std::size_t episode_;
  std::string path_;                    ///< the running episode's directory
  std::unique_ptr<io::OutputDir> out_;  ///< claimed, until the episode ends
  std::optional<io::TrajectoryCsv> csv_;
  std::vector<std::string> written_;
};

/// quadforce.Simulator's core: one episode, rotor thrusts in; record_dir: see EpisodeRecorder.
class SimulatorCore {
 public:
  SimulatorCore(const Scenario& scenario, const std::optional<std::string>& record_dir)
      : batch_(make_batch({scenario}, BatchAction::kRotorThrusts)) {
    if (record_dir) {
      recorder_.emplace(*record_dir, 0);
      recorder_->start(*batch_, scenario);
      batch_->reset(0);
    }
  }
  void reset() {
    const BusyGuard busy(busy_, "Simulator.reset");
    if (recorder_) recorder_->start(*batch_, batch_->scenario(0));
    batch_->reset(0);
    wall_time_s_ = 0.0;
  }
  std::vector<std::string> recorded() const {
    return recorder_ ? recorder_->written() : std::vector<std::string>{};
  }
  /// One control period with these commands (4 real numbers, read by real_numbers()); the
  /// episode's end afterwards.
  std::string step(py::handle thrusts) {
    static const std::string what = "Simulator.step: rotor_thrusts_N";
    static const std::string expected = "4 rotor thrusts (F_F, F_B, F_R, F_L) in N";
    std::array<double, 4> f;
    real_numbers_into(thrusts, f, what, expected);
    const BusyGuard busy(busy_, "Simulator.step");
    if (signals().end != EpisodeEnd::kRunning) {
      throw py::value_error("Simulator.step: the episode has ended (" +
                            std::string(end_name(signals().end)) + ") at t = " +
                            std::to_string(signals().measured.t_s) + " s; call reset()");
    }
    const auto start = std::chrono::steady_clock::now();
    batch_->step(f);
    wall_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (recorder_) recorder_->finish_if_ended(*batch_, wall_time_s_);
    return end_name(signals().end);
  }
  const EpisodeSignals& signals() const { return batch_->signals(0); }
  const EpisodeBatch& batch() const { return *batch_; }
  /// summary.json's text of the episode once it has ended (run()'s for the same commands;
  /// wall_time_s: the time spent in its steps), else None.
  py::object summary_json() const {
    if (signals().end == EpisodeEnd::kRunning) return py::none();
    return py::str(io::summary_json(batch_->scenario(0), batch_->summary(0), wall_time_s_).dump());
  }

 private:
  std::unique_ptr<EpisodeBatch> batch_;
  std::optional<EpisodeRecorder> recorder_;
  double wall_time_s_ = 0.0;
  BusyFlag busy_{"Simulator"};
};

/// The observation's names, in order (EpisodeBatch::observe's rows): trajectory.csv's names
/// for the same quantities.
std::vector<std::string> observation_names() {
  return {kObservationNames.begin(), kObservationNames.end()};
}

/// quadforce.VectorEnv's core: num_envs episodes, their parameters drawn per episode from
/// sweep SPECs, auto-reset on the step after an episode ends (Gymnasium's next-step mode).
class VectorEnvCore {
 public:
  VectorEnvCore(const Scenario& base, std::size_t num_envs, const std::vector<std::string>& params,
                const std::string& action, std::uint64_t seed,
                const std::optional<std::string>& record_dir, std::size_t record_env)
      : action_(action_of(action)),
        variants_(scenario_errors([&] {
          return io::ScenarioVariants(io::ScenarioSource{"scenario " + base.name,
                                                         io::scenario_to_yaml(base), base.name},
                                      {});
        })),
        base_(base),
        rngs_(num_envs),
        values_(num_envs * params.size()),
        pending_reset_(num_envs, 0),
        action_end_(num_envs) {
    if (num_envs == 0) throw py::value_error("num_envs: expected at least 1, got 0");
    for (const std::string& p : params) {
      try {
        params_.push_back(sweep::parse_param(p));
      } catch (const sweep::SweepError& e) {
        throw ScenarioErrorForPython(e.what());
      }
    }
    reseed_unguarded(seed);
    std::vector<Scenario> scenarios;
    scenarios.reserve(num_envs);
    for (std::size_t i = 0; i < num_envs; ++i) scenarios.push_back(draw(i));
    batch_ = make_batch(scenarios, action_);
    if (record_dir) {
      if (record_env >= num_envs) {
        throw py::value_error("VectorEnv: record_env: expected an env in [0, " +
                              std::to_string(num_envs - 1) + "], got " +
                              std::to_string(record_env));
      }
      recorder_.emplace(*record_dir, record_env);
      recorder_->start(*batch_, scenarios[record_env]);
      batch_->reset(record_env);
    }
    // The first reset() draws these again: VectorEnv(seed=s).reset() == reset(seed=s).
    reseed_unguarded(seed);
  }

  std::vector<std::string> recorded() const {
    return recorder_ ? recorder_->written() : std::vector<std::string>{};
  }

  void reseed(std::uint64_t seed) {
    const BusyGuard busy(busy_, "VectorEnv.reset");
    reseed_unguarded(seed);
  }

  void reseed_unguarded(std::uint64_t seed) {
    for (std::size_t i = 0; i < rngs_.size(); ++i) {
      std::seed_seq seq{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(i)};
      rngs_[i].seed(seq);
    }
  }

  std::size_t size() const { return rngs_.size(); }

  /// Every episode from its start, with new draws of the random parameters.
  py::array_t<double> reset_all() {
    const BusyGuard busy(busy_, "VectorEnv.reset");
    for (std::size_t i = 0; i < size(); ++i) restart(i);
    std::fill(pending_reset_.begin(), pending_reset_.end(), 0);
    return observations_unguarded();
  }

  /// One control period: (obs, reward, terminated, truncated, reset, actions) as numpy
  /// arrays, actions as real_numbers() read them (float64, the shape given). An episode whose
  /// action is not finite ends there, terminated, unstepped, in every action mode (in
  /// force_setpoint mode the paper controller could otherwise clip an infinite f_d into finite
  /// thrusts, or carry a NaN in its filter).
  py::tuple step(py::handle given) {
    const std::size_t n = size();
    const std::size_t width = action_size(action_);
    const std::vector<Shape> shapes =
        width == 1 ? std::vector<Shape>{{n, 1}, {n}} : std::vector<Shape>{{n, width}};
    RealNumbers actions = real_numbers(given, shapes, "VectorEnv.step: actions");
    const BusyGuard busy(busy_, "VectorEnv.step");
    // Next-step auto-reset: episodes that ended at the last step start again now, unstepped.
    const std::vector<std::uint8_t> reset = pending_reset_;
    std::vector<std::uint8_t> hold = reset;
    if (std::find(reset.begin(), reset.end(), 1) != reset.end()) {
      for (std::size_t i = 0; i < n; ++i) {
        if (reset[i] != 0) restart(i);
      }
    }
    const auto finite = [](double v) { return std::isfinite(v); };
    const bool all_finite = std::all_of(actions.values.begin(), actions.values.end(), finite);
    for (std::size_t i = 0; !all_finite && i < n; ++i) {
      if (reset[i] != 0) continue;
      for (std::size_t j = 0; j < width; ++j) {
        if (!std::isfinite(actions.values[i * width + j])) {
          hold[i] = 1;
          action_end_[i] = action_ == BatchAction::kRotorThrusts
                               ? "the action holds a non-finite rotor thrust"
                               : "the action holds a non-finite force setpoint f_d";
        }
      }
    }
    py::array_t<double> obs({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(kObservationSize)});
    py::array_t<double> reward(static_cast<py::ssize_t>(n));
    {
      py::gil_scoped_release unlocked;
      batch_->step(actions.values, hold);
      batch_->observe({obs.mutable_data(), n * kObservationSize}, {reward.mutable_data(), n});
    }
    if (recorder_) recorder_->finish_if_ended(*batch_, std::numeric_limits<double>::quiet_NaN());
    py::array_t<bool> terminated(static_cast<py::ssize_t>(n));
    py::array_t<bool> truncated(static_cast<py::ssize_t>(n));
    py::array_t<bool> was_reset(static_cast<py::ssize_t>(n));
    double* r = reward.mutable_data();
    bool* term = terminated.mutable_data();
    bool* trunc = truncated.mutable_data();
    bool* res = was_reset.mutable_data();
    for (std::size_t i = 0; i < n; ++i) {
      const EpisodeEnd end = batch_->end(i);
      res[i] = reset[i] != 0;
      term[i] = !res[i] && (end == EpisodeEnd::kDiverged || !action_end_[i].empty());
      trunc[i] = !res[i] && !term[i] && end == EpisodeEnd::kDuration;
      if (res[i]) r[i] = 0.0;
      pending_reset_[i] = term[i] || trunc[i] ? 1 : 0;
    }
    std::vector<py::ssize_t> shape(actions.shape.begin(), actions.shape.end());
    py::array_t<double> read(shape);
    std::copy(actions.values.begin(), actions.values.end(), read.mutable_data());
    return py::make_tuple(obs, reward, terminated, truncated, was_reset, read);
  }

  py::array_t<double> observations() const {
    const BusyGuard busy(busy_, "VectorEnv.observations");
    return observations_unguarded();
  }

  py::array_t<double> observations_unguarded() const {
    py::array_t<double> obs({static_cast<py::ssize_t>(size()), static_cast<py::ssize_t>(kObservationSize)});
    batch_->observe({obs.mutable_data(), size() * kObservationSize});
    return obs;
  }

  /// The randomised parameters of each episode now: shape (num_envs, number of params).
  py::array_t<double> parameter_values() const {
    const BusyGuard busy(busy_, "VectorEnv.parameter_values");
    py::array_t<double> a({static_cast<py::ssize_t>(size()), static_cast<py::ssize_t>(params_.size())});
    std::copy(values_.begin(), values_.end(), a.mutable_data());
    return a;
  }
  std::vector<std::string> parameter_names() const {
    std::vector<std::string> names;
    for (const sweep::Param& p : params_) names.push_back(p.key);
    return names;
  }
  /// summary.json's text of each episode that ended at the last step (terminated or truncated)
  /// and was stepped to its end, else None (running, reset, or ended by a non-finite action,
  /// which is not stepped). wall_time_s is null: the episodes share their steps.
  std::vector<py::object> summaries() const {
    const BusyGuard busy(busy_, "VectorEnv.summaries");
    std::vector<py::object> out;
    out.reserve(size());
    for (std::size_t i = 0; i < size(); ++i) {
      const bool ended = pending_reset_[i] != 0 && action_end_[i].empty() &&
                         batch_->end(i) != EpisodeEnd::kRunning;
      out.push_back(ended ? py::object(py::str(io::summary_json(batch_->scenario(i), batch_->summary(i),
                                                               std::numeric_limits<double>::quiet_NaN())
                                                   .dump()))
                          : py::object(py::none()));
    }
    return out;
  }
  /// Why each episode diverged ("" where it did not), as the last step left them.
  std::vector<std::string> divergences() const {
    const BusyGuard busy(busy_, "VectorEnv.divergences");
    std::vector<std::string> causes;
    for (std::size_t i = 0; i < size(); ++i) {
      causes.push_back(action_end_[i].empty() ? batch_->divergence(i) : action_end_[i]);
    }
    return causes;
  }
  const EpisodeBatch& batch() const { return *batch_; }
  /// Episode i's scenario now (checked index).
  Scenario scenario(std::size_t i) const {
    const BusyGuard busy(busy_, "VectorEnv.scenario");
    if (i >= size()) {
      throw py::index_error("VectorEnv.scenario: env " + std::to_string(i) + " of " +
                            std::to_string(size()));
    }
    return batch_->scenario(i);
  }
  BatchAction action() const { return action_; }

 private:
  /// Episode i's scenario: the base with its parameters (random ones drawn anew; a list or a
  /// range gives episode i its value i modulo the count).
  Scenario draw(std::size_t i) {
    if (params_.empty()) return base_;
    std::vector<std::string> overrides;
    for (std::size_t j = 0; j < params_.size(); ++j) {
      const sweep::Param& p = params_[j];
      std::string text;
      if (p.is_random()) {
        const double v = sweep::draw(p, rngs_[i]);
        values_[i * params_.size() + j] = v;
        text = sweep::format_number(v);
      } else {
        text = p.values[i % p.values.size()];
        values_[i * params_.size() + j] = io::yaml_number(text).value_or(std::nan(""));
      }
      overrides.push_back(p.key + "=" + text);
    }
    try {
      return variants_.load(overrides);
    } catch (const io::ScenarioError& e) {
      std::string drawn;
      for (const std::string& o : overrides) drawn += (drawn.empty() ? "" : ", ") + o;
      throw ScenarioErrorForPython("env " + std::to_string(i) + " (" + drawn + "): " + e.what());
    }
  }

  void restart(std::size_t i) {
    action_end_[i].clear();
    const bool recorded = recorder_ && recorder_->episode() == i;
    if (params_.empty()) {
      if (recorded) recorder_->start(*batch_, base_);
      batch_->reset(i);
    } else {
      const Scenario s = draw(i);
      if (recorded) recorder_->start(*batch_, s);
      scenario_errors([&] { batch_->reset(i, s); });
    }
  }

  BatchAction action_;
  io::ScenarioVariants variants_;
  Scenario base_;
  std::vector<sweep::Param> params_;
  std::vector<std::mt19937_64> rngs_;
  std::vector<double> values_;
  std::vector<std::uint8_t> pending_reset_;
  /// Why an episode ended at the last step for its action (not finite), or empty.
  std::vector<std::string> action_end_;
  std::unique_ptr<EpisodeBatch> batch_;
  std::optional<EpisodeRecorder> recorder_;
  mutable BusyFlag busy_{"VectorEnv"};
};

}  // namespace

}  // namespace quadforce::python

QUADFORCE_CHECKED_CLASS(quadforce::python::StateValues)
QUADFORCE_CHECKED_CLASS(quadforce::python::ContactValues)
QUADFORCE_CHECKED_CLASS(quadforce::python::SimulatorCore)
QUADFORCE_CHECKED_CLASS(quadforce::python::VectorEnvCore)

namespace quadforce::python {

void bind_stepping(py::module_& m) {
  py::class_<StateValues>(m, "State",
                          "The vehicle's true state at a tick (world frame W z up; body frame B "
                          "x forward, y left, z up; SI units).")
      .def_property_readonly("position_W_m", [](const StateValues& s) { return array_of(s.p_W_m, 3); },
                             "Centre-of-gravity position in W (m), shape (3,).")
      .def_property_readonly("velocity_W_m_s", [](const StateValues& s) { return array_of(s.v_W_m_s, 3); },
                             "Centre-of-gravity velocity in W (m/s), shape (3,).")
      .def_property_readonly("quaternion_WB", [](const StateValues& s) { return array_of(s.q_WB, 4); },
                             "Attitude B -> W as a unit quaternion (x, y, z, w).")
      .def_property_readonly("body_rates_B_rad_s", [](const StateValues& s) { return array_of(s.w_B_rad_s, 3); },
                             "Angular velocity of B in W, expressed in B (rad/s), shape (3,).")
      .def_property_readonly("rotor_thrust_N", [](const StateValues& s) { return array_of(s.rotor_thrust_N, 4); },
                             "The rotors' thrust now [F_F, F_B, F_R, F_L] (N): the motor-lag "
                             "states, or (without lag) the command in force.")
      .def_readonly("roll_rad", &StateValues::roll_rad, "Z-Y-X roll (rad).")
      .def_readonly("pitch_rad", &StateValues::pitch_rad, "Z-Y-X pitch (rad).")
      .def_readonly("yaw_rad", &StateValues::yaw_rad, "Z-Y-X yaw (rad), unwrapped (continuous over turns).");

  py::class_<ContactValues>(m, "Contact", "The true contact with the surface at a tick.")
      .def_readonly("penetration_m", &ContactValues::penetration_m,
                    "Depth of the tool point beyond the surface (m); negative when apart.")
      .def_readonly("normal_force_N", &ContactValues::normal_force_N,
                    "Normal contact force, compressive positive (N): f_e.")
      .def_property_readonly("force_W_N", [](const ContactValues& c) { return array_of(c.force_W_N, 3); },
                             "Contact force on the vehicle in W (N), shape (3,).")
      .def_property_readonly("torque_B_Nm", [](const ContactValues& c) { return array_of(c.torque_B_Nm, 3); },
                             "Contact torque about the centre of gravity in B (N m), shape (3,).");

  py::class_<SimulatorCore>(m, "_SimulatorCore")
      .def(py::init<const Scenario&, const std::optional<std::string>&>(), py::arg("scenario"),
           py::arg("record"))
      .def_property_readonly("recorded", &SimulatorCore::recorded)
      .def("reset", [](SimulatorCore& s) { s.reset(); })
      .def("step", [](SimulatorCore& s, py::handle f) { return s.step(f); }, py::arg("thrusts_N"))
      .def_property_readonly("time_s", [](const SimulatorCore& s) { return s.signals().measured.t_s; })
      .def_property_readonly("tick", [](const SimulatorCore& s) { return s.signals().tick; })
      .def_property_readonly("control_every", [](const SimulatorCore& s) { return s.batch().control_every(); })
      .def_property_readonly("end", [](const SimulatorCore& s) { return end_name(s.signals().end); })
      .def_property_readonly("cause", [](const SimulatorCore& s) { return s.batch().divergence(0); })
      .def_property_readonly("divergence_message", [](const SimulatorCore& s) {
        // The Simulator's own text of a divergence (what run() and the CLI print).
        return std::string(SimulationDiverged(s.signals().measured.t_s, s.batch().divergence(0)).what());
      })
      .def_property_readonly("measurement", [](const SimulatorCore& s) { return s.signals().measured; })
      .def_property_readonly("references", [](const SimulatorCore& s) { return references_of(s.signals().measured); })
      .def_property_readonly("state", [](const SimulatorCore& s) { return state_of(s.signals()); })
      .def_property_readonly("contact", [](const SimulatorCore& s) { return contact_of(s.signals()); })
      .def_property_readonly("command_N", [](const SimulatorCore& s) { return array_of(s.signals().command_N, 4); })
      .def_property_readonly("saturated", [](const SimulatorCore& s) { return s.signals().saturated; })
      .def_property_readonly("scenario", [](const SimulatorCore& s) { return s.batch().scenario(0); })
      .def_property_readonly("summary_json", [](const SimulatorCore& s) { return s.summary_json(); });

  py::class_<VectorEnvCore>(m, "_VectorEnvCore")
      .def(py::init<const Scenario&, std::size_t, const std::vector<std::string>&, const std::string&,
                    std::uint64_t, const std::optional<std::string>&, std::size_t>(),
           py::arg("scenario"), py::arg("num_envs"), py::arg("params"), py::arg("action"),
           py::arg("seed"), py::arg("record"), py::arg("record_env"))
      .def_property_readonly("recorded", &VectorEnvCore::recorded)
      .def("reseed", [](VectorEnvCore& e, std::uint64_t seed) { e.reseed(seed); }, py::arg("seed"))
      .def("reset_all", [](VectorEnvCore& e) { return e.reset_all(); })
      .def("step", [](VectorEnvCore& e, py::handle a) { return e.step(a); }, py::arg("actions"))
      .def("observations", [](const VectorEnvCore& e) { return e.observations(); })
      .def("parameter_values", [](const VectorEnvCore& e) { return e.parameter_values(); })
      .def("parameter_names", [](const VectorEnvCore& e) { return e.parameter_names(); })
      .def("divergences", [](const VectorEnvCore& e) { return e.divergences(); })
      .def("summaries", [](const VectorEnvCore& e) { return e.summaries(); })
      .def("scenario", [](const VectorEnvCore& e, std::size_t i) { return e.scenario(i); })
      .def_property_readonly("num_envs", [](const VectorEnvCore& e) { return e.size(); })
      .def_property_readonly("thrust_limits", [](const VectorEnvCore& e) {
        const RotorParams& r = e.batch().scenario(0).plant.vehicle.rotor;
        return py::make_tuple(r.thrust_min_N, r.thrust_max_N);
      })
      .def_property_readonly("control_every", [](const VectorEnvCore& e) { return e.batch().control_every(); })
      .def_property_readonly_static("observation_names", [](py::object) { return observation_names(); });
}

}  // namespace quadforce::python
