// quadforce._run, behind quadforce.run(): one whole run in C++ (Simulator::simulate), its
// trajectory collected into one buffer that numpy then owns without a copy, and its summary as
// summary.json's text. The built-in controller runs without the GIL; a Python controller is
// called through PythonController, with the GIL held, once per control period.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "quadforce/io/summary_json.hpp"
#include "quadforce/io/system_memory.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/engine/simulator.hpp"

namespace quadforce::python {

namespace {

/// Where a run driven from Python sees Ctrl-C. After every kTicksPerClockRead physics ticks
/// of the run it reads the clock; at least kSignalCheckPeriod after its last look it takes the
/// GIL and runs Python's signal handlers (PyErr_CheckSignals), keeping what one raises. Python
/// runs handlers in the main thread only, so a run in another thread never looks.
class SignalWatch {
 public:
  /// 10 ms: a Ctrl-C stops a run within about that much of its work, and the run takes the
  /// GIL a hundred times a second at most (a thread holding it then makes the run wait up to
  /// Python's switch interval, 5 ms).
  static constexpr std::chrono::milliseconds kSignalCheckPeriod{10};
  /// The clock is read once per 1024 physics ticks (some 60 us of the core's work), not more
  /// often: a read costs as much as a few ticks.
  static constexpr long long kTicksPerClockRead = 1024;

  SignalWatch() : active_(is_main_thread()) {}

  /// After `ticks` more physics ticks: whether a signal handler has raised (call without the
  /// GIL, or with it).
  bool raised_after(long long ticks) {
    if (raised_) return true;
    if (!active_ || (ticks_since_clock_ += ticks) < kTicksPerClockRead) return false;
    ticks_since_clock_ = 0;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_look_ < kSignalCheckPeriod) return false;
    last_look_ = now;
    const py::gil_scoped_acquire gil;  // the run may hold it already (a Python controller)
    if (PyErr_CheckSignals() == 0) return false;
    raised_.emplace();  // fetches the handler's exception
    return true;
  }
  bool raised() const { return raised_.has_value(); }
  /// Raises what the handler raised (call with the GIL).
  [[noreturn]] void raise() {
    py::error_already_set e = std::move(*raised_);
    raised_.reset();
    throw e;
  }

 private:
  static bool is_main_thread() {
    const py::module_ threading = py::module_::import("threading");
    return threading.attr("current_thread")().is(threading.attr("main_thread")());
  }

  bool active_;
  long long ticks_since_clock_ = 0;
  std::chrono::steady_clock::time_point last_look_ = std::chrono::steady_clock::now();
  std::optional<py::error_already_set> raised_;
};

/// Thrown out of a run by TrajectoryBuffer when a signal handler raised (KeyboardInterrupt):
/// the SignalWatch keeps the Python exception, raised once the run has unwound.
struct Interrupted {};

/// The trajectory's rows, each the values of `layout`'s columns of a sample (trajectory.csv's
/// values in its column order), one after the other in one vector. At each sample it lets
/// `watch` look for signals, and stops the run by throwing Interrupted when a handler raised.
class TrajectoryBuffer final : public SampleSink {
 public:
  TrajectoryBuffer(std::size_t expected_samples, const io::TrajectoryLayout& layout,
                   long long output_every, SignalWatch& watch)
      : extra_(layout.extra_columns()), output_every_(output_every), watch_(watch) {
    values_.reserve(expected_samples * layout.column_count());
  }
  void on_sample(const Sample& sample) override {
    const io::TrajectoryRow row = io::trajectory_row(sample);
    values_.insert(values_.end(), row.begin(), row.end());
    for (const io::TrajectoryColumn& c : extra_) values_.push_back(c.value(sample));
    if (watch_.raised_after(output_every_)) throw Interrupted{};
  }
  std::vector<double> take() { return std::move(values_); }

 private:
  std::vector<io::TrajectoryColumn> extra_;
  std::vector<double> values_;
  long long output_every_;  // physics ticks per sample
  SignalWatch& watch_;
};

/// A built-in controller that lets `watch` look for signals at each control update, for runs
/// whose samples are too far apart to look there (kWatchControlAbove). update() is noexcept:
/// once a handler raised it returns NaN thrusts, which end the run. It hides the controller's
/// type from the simulator, which then runs the paper's law through its virtual update
/// instead of inline: the same arithmetic (tested: PaperController through a callback gives
/// the built-in run's bits), a little slower.
class WatchingController final : public Controller {
 public:
  /// Sample spacing (physics ticks) above which the control updates are watched too: 2^16
  /// ticks, some 4 ms of the core's work.
  static constexpr long long kWatchControlAbove = 1 << 16;

  WatchingController(Controller& inner, SignalWatch& watch, long long control_every)
      : inner_(inner), watch_(watch), control_every_(control_every) {}
  void reset() noexcept override { inner_.reset(); }
  void update(const ControllerInput& in, double dt_s, ControllerOutput& out) noexcept override {
    bool raised = true;
    try {
      raised = watch_.raised_after(control_every_);
    } catch (...) {  // no memory for the exception: stop the run all the same
    }
    if (!raised) {
      inner_.update(in, dt_s, out);
      return;
    }
    for (double& f : out.rotor_thrust_N) f = std::numeric_limits<double>::quiet_NaN();
  }

 private:
  Controller& inner_;
  SignalWatch& watch_;
  long long control_every_;
};

/// Refuses, before the run, a trajectory that cannot fit in this process's memory.
void check_memory(std::size_t samples, const io::TrajectoryLayout& layout) {
  const std::uint64_t needed = std::uint64_t{samples} * layout.row_bytes();
  const std::uint64_t usable = io::usable_memory_bytes();
  if (usable == 0 || needed <= usable) return;
  const std::uint64_t coarser = (needed + usable - 1) / usable;
  PyErr_SetString(PyExc_MemoryError,
                  ("run: the trajectory of " + std::to_string(samples) + " samples needs about " +
                   io::describe_bytes(needed) + " of memory, more than the " +
                   io::describe_bytes(usable) + " this process can use; use an output.dt at least " +
                   std::to_string(coarser) + " times coarser")
                      .c_str());
  throw py::error_already_set();
}

/// A Python callable as a Controller: fn(t_s, measurement, references) -> 4 rotor thrusts or a
/// ControlOutput, called with the GIL held (the caller holds it for the whole run). update() is
/// noexcept: an exception of fn, or a wrong return, is kept and the update returns NaN thrusts,
/// which stop the run; the caller raises the kept exception after it.
class PythonController final : public Controller {
 public:
  explicit PythonController(py::object fn) : fn_(std::move(fn)) {}

  void reset() noexcept override {}

  void update(const ControllerInput& in, double /*dt_s*/, ControllerOutput& out) noexcept override {
    if (!error_) {
      try {
        apply(fn_(in.t_s, measurement_object(in), references_object(in)), in.t_s, out);
        return;
      } catch (py::error_already_set& e) {
        error_ = std::move(e);
      } catch (py::builtin_exception& e) {
        e.set_error();
        error_ = py::error_already_set();
      } catch (const std::exception& e) {
        PyErr_SetString(PyExc_RuntimeError, e.what());
        error_ = py::error_already_set();
      } catch (...) {
        PyErr_SetString(PyExc_RuntimeError, "controller: an unknown C++ exception");
        error_ = py::error_already_set();
      }
    }
    for (double& f : out.rotor_thrust_N) f = std::numeric_limits<double>::quiet_NaN();
  }

  /// Raises the exception that stopped the run, if one did.
  void raise_kept_error() {
    if (error_) {
      py::error_already_set e = std::move(*error_);
      error_.reset();
      throw e;
    }
  }

 private:
  /// "controller at t = 0.005 s: ", the start of its messages.
  static std::string at(double t_s) {
    return "controller at t = " + std::string(py::repr(py::float_(t_s))) + " s: ";
  }

  static void check_finite(const double (&f)[4], double t_s, const char* what) {
    for (double v : f) {
      if (!std::isfinite(v)) {
        throw py::value_error(at(t_s) + what + " must be 4 finite rotor thrusts (N), got " +
                              std::string(py::repr(py::make_tuple(f[0], f[1], f[2], f[3]))));
      }
    }
  }

  static void apply(const py::object& result, double t_s, ControllerOutput& out) {
    if (py::isinstance<ControllerOutput>(result)) {
      const auto& o = result.cast<const ControllerOutput&>();
      check_finite(o.rotor_thrust_N, t_s, "ControlOutput.rotor_thrust_N");
      const double z_cmd_m = std::isnan(o.z_cmd_m) ? out.z_cmd_m : o.z_cmd_m;
      out = o;
      out.z_cmd_m = z_cmd_m;
      return;
    }
    static const std::string what = "return value";
    static const std::string expected =
        "4 rotor thrusts (F_F, F_B, F_R, F_L) in N, or a quadforce.ControlOutput";
    double thrusts[4];
    try {
      real_numbers_into(result, thrusts, what, expected);
    } catch (const py::type_error& e) {
      throw py::type_error(at(t_s) + e.what());
    } catch (const py::value_error& e) {
      throw py::value_error(at(t_s) + e.what());
    }
    check_finite(thrusts, t_s, "its return");
    for (int i = 0; i < 4; ++i) out.rotor_thrust_N[i] = thrusts[i];
  }

  py::object fn_;
  std::optional<py::error_already_set> error_;
};

/// (trajectory, summary.json's text, None or (time_s, cause, message) of a divergence).
py::tuple run(const Scenario& scenario, const py::object& controller) {
  const Simulator sim = scenario_errors([&] { return Simulator(scenario); });
  const std::size_t samples = io::trajectory_samples(sim.ticks());
  const io::TrajectoryLayout layout = io::trajectory_layout(scenario);
  check_memory(samples, layout);
  SignalWatch watch;
  TrajectoryBuffer trajectory(samples, layout, sim.ticks().output_every, watch);
  BatchRunResult r;
  double wall_time_s = 0.0;
  using Clock = std::chrono::steady_clock;
  if (controller.is_none()) {
    const std::unique_ptr<Controller> built_in =
        scenario_errors([&] { return controller_registry().make(scenario); });
    std::optional<WatchingController> watching;
    if (sim.ticks().output_every > WatchingController::kWatchControlAbove) {
      watching.emplace(*built_in, watch, sim.ticks().control_every);
    }
    {
      const py::gil_scoped_release no_gil;
      const auto start = Clock::now();
      try {
        // Watched through its updates (sparse output), else as the CLI runs it: the kind's
        // compiled law inline where it has one (the same bits).
        r = watching ? sim.simulate(*watching, &trajectory)
                     : controller_registry().simulate(sim, *built_in, &trajectory);
      } catch (const Interrupted&) {
      }
      wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
    }
    if (watch.raised()) watch.raise();
  } else {
    PythonController python(controller);
    const auto start = Clock::now();
    try {
      r = sim.simulate(python, &trajectory);
    } catch (const Interrupted&) {
      watch.raise();
    }
    wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
    python.raise_kept_error();
  }
  py::object diverged = py::none();
  if (r.diverged) {
    diverged = py::make_tuple(r.diverged->time_s(), r.diverged->cause(), std::string(r.diverged->what()));
  }
  const std::string summary = io::summary_json(scenario, r.summary, wall_time_s).dump();
  return py::make_tuple(trajectory_array(trajectory.take(), layout), summary, diverged);
}

}  // namespace

py::dtype trajectory_dtype(const io::TrajectoryLayout& layout) {
  py::list fields;
  for (const io::TrajectoryColumn& c : layout.columns()) {
    fields.append(py::make_tuple(std::string(c.name), "f8"));
  }
  return py::dtype::from_args(fields);
}

py::array trajectory_array(std::vector<double> values, const io::TrajectoryLayout& layout) {
  auto* owned = new std::vector<double>(std::move(values));
  const py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  const auto rows = static_cast<py::ssize_t>(owned->size() / layout.column_count());
  const auto row_bytes = static_cast<py::ssize_t>(layout.row_bytes());
  return py::array(trajectory_dtype(layout), {rows}, {row_bytes}, owned->data(), owner);
}

void bind_runs(py::module_& m) {
  m.def("_run", &run, py::arg("scenario"), py::arg("controller"),
        "One whole run: (trajectory, summary.json's text, None or (time_s, cause, message) "
        "when it diverged). controller: None (the scenario's controller.kind) or "
        "fn(t_s, measurement, references).");
}

}  // namespace quadforce::python
