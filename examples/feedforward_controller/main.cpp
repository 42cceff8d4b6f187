// A user-defined controller run by the quadforce command line: the paper's controller
// (eq. 3-13) plus a thrust feed-forward of the desired contact force.
//
// Pressing on a ceiling above it with a force f_d, the vehicle must produce a thrust of
// m g + f_d. The paper's force loop reaches it through its admittance filter and the altitude
// PID's integral; the feed-forward adds f_d directly once the force loop is engaged: each of
// the four rotors f_d / 4 more (N), and the demanded collective thrust U[0] = u_T f_d more.
//
// Registered as controller.kind `paper_feedforward`, it runs from every subcommand:
//   app run paper-force --set controller.kind=paper_feedforward --out runs/feedforward
//   app sweep paper-force --set controller.kind=paper_feedforward --param ... --out ...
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
  /// controller parameters are invalid: the registry reports it as a scenario error.
  explicit FeedforwardController(const quadforce::Scenario& scenario)
      : paper_(quadforce::paper_controller_params(scenario)) {}

  void reset() noexcept override { paper_.reset(); }

  void update(const quadforce::ControllerInput& in, double dt_s,
              quadforce::ControllerOutput& out) noexcept override {
    paper_.update(in, dt_s, out);
    if (!out.force_control_engaged) return;
    const double f_d_N = in.f_desired_N;  // compressive positive: pushes the vehicle down
    for (double& thrust_N : out.rotor_thrust_N) thrust_N += f_d_N / 4.0;
    out.U[0] += f_d_N;  // u_T (N); the torques are unchanged (equal shares on four rotors)
  }

 private:
  quadforce::PaperController paper_;
};

}  // namespace

int main(int argc, char** argv) {
  quadforce::register_controller(
      "paper_feedforward",
      "the paper's controller plus a thrust feed-forward of f_d while the force loop is engaged "
      "(examples/feedforward_controller)",
      [](const quadforce::Scenario& scenario) -> std::unique_ptr<quadforce::Controller> {
        return std::make_unique<FeedforwardController>(scenario);
      });
  return quadforce::cli::run(argc, argv);
}
