// A user-defined controller run by the quadforce command line: the paper's controller
// (eq. 3-13) plus a thrust feed-forward of the desired contact force.
//
// Pressing on a ceiling above it with a force f_d, the vehicle must produce a thrust of
// m g + f_d. The paper's force loop reaches it through its admittance filter and the altitude
// PID's integral; the feed-forward adds g f_d directly once the force loop is engaged: each of
// the four rotors g f_d / 4 more (N), and the demanded collective thrust U[0] = u_T g f_d more.
// g is the kind's parameter controller.params.feedforward_gain (unitless, default 1, in
// [0, 2]; 0 is the paper's controller alone), registered with the kind below.
//
// Registered as controller.kind `paper_feedforward`, it runs from every subcommand:
//   app run paper-force --set controller.kind=paper_feedforward --out runs/feedforward
//   app run paper-force --set controller.kind=paper_feedforward \
//       --set controller.params.feedforward_gain=0.5 --out runs/feedforward-half
//   app sweep paper-force --set controller.kind=paper_feedforward \
//       --param controller.params.feedforward_gain=0:2:5 --out runs/feedforward-sweep
#include <memory>
#include <utility>

#include "quadforce/cli/cli.hpp"
#include "quadforce/control/controller.hpp"
#include "quadforce/control/paper_controller.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/sim/scenario.hpp"

namespace {

class FeedforwardController final : public quadforce::Controller {
 public:
  /// Throws std::invalid_argument (naming the scenario key) when the scenario's paper
  /// controller parameters are invalid, or when it holds no feedforward_gain (a scenario made in
  /// C++ without it): the registry reports it as a scenario error.
  explicit FeedforwardController(const quadforce::Scenario& scenario)
      : paper_(quadforce::paper_controller_params(scenario)),
        gain_(scenario.controller_params.at("feedforward_gain")) {}

  void reset() noexcept override { paper_.reset(); }

  void update(const quadforce::ControllerInput& in, double dt_s,
              quadforce::ControllerOutput& out) noexcept override {
    paper_.update(in, dt_s, out);
    if (!out.force_control_engaged) return;
    // Compressive positive: pushes the vehicle down. With gain_ = 1 this is f_d itself, bit
    // for bit the feed-forward this example had before it had a parameter.
    const double f_d_N = gain_ * in.f_desired_N;
    for (double& thrust_N : out.rotor_thrust_N) thrust_N += f_d_N / 4.0;
    out.U[0] += f_d_N;  // u_T (N); the torques are unchanged (equal shares on four rotors)
  }

 private:
  quadforce::PaperController paper_;
  double gain_;  ///< controller.params.feedforward_gain
};

}  // namespace

int main(int argc, char** argv) {
  quadforce::register_controller(
      "paper_feedforward",
      "the paper's controller plus a thrust feed-forward of f_d while the force loop is engaged "
      "(examples/feedforward_controller)",
      {{.name = "feedforward_gain",
        .unit = "1",
        .default_value = 1.0,
        .min = 0.0,
        .max = 2.0,
        .meaning = "the fraction of f_d fed forward to the thrust once the force loop is "
                   "engaged: 0 is the paper's controller alone, 1 the whole f_d"}},
      [](const quadforce::Scenario& scenario) -> std::unique_ptr<quadforce::Controller> {
        return std::make_unique<FeedforwardController>(scenario);
      });
  return quadforce::cli::run(argc, argv);
}
