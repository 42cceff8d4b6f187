// The sensor stage with state (sim/sensors.hpp): a force/torque sensor sampled every m ticks
// and delayed by d ticks reads, at tick k, the true contact force of tick m floor((k - d) / m)
// (0 before k = d), bit for bit, alone (a run's controller and its trajectory's f_measured) and
// in SIMD lanes (an EpisodeBatch); the truth (trajectory, metrics, EpisodeSignals::truth) is
// untouched by it; its parameters are refused at their keys when they are not whole ticks.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "quadforce/control/paper_controller.hpp"
#include "quadforce/engine/episode_batch.hpp"
#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/kinds/scenario_check.hpp"

namespace quadforce {
namespace {

constexpr long long kEvery = 5;   // samples every 5 ms
constexpr long long kDelay = 20;  // 20 ms late

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

/// The first 12 s of paper-force (first contact near 10 s), a sample at every tick.
Scenario pressing(std::vector<std::string> sets = {}) {
  sets.insert(sets.begin(), {"output.dt=0.001", "duration=12"});
  return io::load_scenario(*io::builtin_source("paper-force"), sets);
}

Scenario sampled(std::vector<std::string> sets = {}) {
  sets.insert(sets.begin(), {"sensors.model=sampled_force", "sensors.force_sample_period=0.005",
                             "sensors.force_delay=0.02"});
  return pressing(sets);
}

struct Recorder final : SampleSink {
  std::vector<Sample> samples;
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

/// The paper's controller, keeping what it is given at each update.
struct Listening final : Controller {
  explicit Listening(const Scenario& s) : inner(paper_controller_params(s)) {}
  void reset() noexcept override { inner.reset(); }
  void update(const ControllerInput& in, double dt_s, ControllerOutput& out) noexcept override {
    given.push_back(in);
    inner.update(in, dt_s, out);
  }
  PaperController inner;
  std::vector<ControllerInput> given;
};

/// What the sensor reads at tick k: the truth of the last sample that arrived, or 0.
double expected_reading(const std::vector<Sample>& truth, long long k) {
  if (k < kDelay) return 0.0;
  const long long j = (k - kDelay) / kEvery * kEvery;
  return truth[static_cast<std::size_t>(j)].contact.normal_force_N;
}

TEST(SensorStage, ASampledDelayedForceReadsTheTruthOfTheSampleThatArrivedBitForBit) {
  const Scenario s = sampled();
  Listening controller(s);
  Recorder truth;
  const BatchRunResult r = Simulator(s).simulate(controller, &truth);
  ASSERT_FALSE(r.diverged);
  ASSERT_EQ(controller.given.size(), truth.samples.size());  // control_dt = physics_dt
  long long nonzero = 0;
  for (std::size_t k = 0; k < truth.samples.size(); ++k) {
    const double reading = expected_reading(truth.samples, static_cast<long long>(k));
    ASSERT_EQ(bits(controller.given[k].f_contact_N), bits(reading)) << "tick " << k;
    ASSERT_EQ(bits(truth.samples[k].f_measured_N), bits(reading)) << "f_measured, tick " << k;
    // The state is not the sensor's: it stays the truth.
    ASSERT_EQ(bits(controller.given[k].p_W_m[2]), bits(truth.samples[k].state.p_W_m.z()));
    nonzero += reading != 0.0;
  }
  EXPECT_GT(nonzero, 1000) << "the run must press the ceiling";
}

TEST(SensorStage, TheDelayShiftsTheForceStepByExactlyTheConfiguredTime) {
  // The contact's first sample tick j (the first multiple of m with f > 0) reaches the
  // controller at j + d: the step in the reading is d = 20 ms after the sampled step.
  const Scenario s = sampled();
  Listening controller(s);
  Recorder truth;
  (void)Simulator(s).simulate(controller, &truth);
  long long sampled_step = -1, read_step = -1;
  for (std::size_t k = 0; k < truth.samples.size(); ++k) {
    const long long tick = static_cast<long long>(k);
    if (sampled_step < 0 && tick % kEvery == 0 && truth.samples[k].contact.normal_force_N > 0.0) {
      sampled_step = tick;
    }
    if (read_step < 0 && controller.given[k].f_contact_N > 0.0) read_step = tick;
  }
  ASSERT_GT(sampled_step, 0);
  EXPECT_EQ(read_step - sampled_step, kDelay);
  EXPECT_EQ(bits(controller.given[static_cast<std::size_t>(read_step)].t_s -
                 truth.samples[static_cast<std::size_t>(sampled_step)].t_s),
            bits(truth.samples[static_cast<std::size_t>(read_step)].t_s -
                 truth.samples[static_cast<std::size_t>(sampled_step)].t_s));
}

TEST(SensorStage, LanesOfABatchReadTheirOwnDelayedSamplesAndShowTheTruthBeside) {
  // Four episodes in one group of lanes, with different stiffnesses, driven by the paper's
  // law from the schedule's f_d; each lane's measurement is its own truth, sampled and delayed.
  std::vector<Scenario> scenarios;
  for (int i = 0; i < 4; ++i) {
    scenarios.push_back(sampled({"environment.surface.stiffness=" + std::to_string(800 + 200 * i)}));
  }
  EpisodeBatch batch(scenarios, BatchAction::kForceSetpoint,
                     controller_registry().compiled_law("paper"));
  std::vector<std::vector<double>> truth(4), reading(4);
  std::vector<double> actions(4);
  for (;;) {
    bool running = false;
    for (std::size_t i = 0; i < 4; ++i) {
      const EpisodeSignals& e = batch.signals(i);
      if (e.end != EpisodeEnd::kRunning) continue;
      ASSERT_EQ(static_cast<long long>(truth[i].size()), e.tick);
      truth[i].push_back(e.truth().f_contact_N);
      reading[i].push_back(e.measured.f_contact_N);
      actions[i] = e.measured.f_desired_N;
      running = true;
    }
    if (!running) break;
    batch.step(actions);
  }
  for (std::size_t i = 0; i < 4; ++i) {
    long long nonzero = 0;
    for (std::size_t k = 0; k < truth[i].size(); ++k) {
      const long long tick = static_cast<long long>(k);
      const double want =
          tick < kDelay ? 0.0 : truth[i][static_cast<std::size_t>((tick - kDelay) / kEvery * kEvery)];
      ASSERT_EQ(bits(reading[i][k]), bits(want)) << "episode " << i << " tick " << k;
      nonzero += want != 0.0;
    }
    EXPECT_GT(nonzero, 1000) << "episode " << i;
  }
  // Stiffer ceilings press back harder: the lanes hold different truths.
  EXPECT_NE(truth[0].back(), truth[3].back());
}

TEST(SensorStage, IdealSensorsHandTheTruthOverAndTheSampledModelLeavesTheTruthAlone) {
  // With ideal sensors the controller is given the truth of its tick; the sampled model's
  // run differs in what the controller does, but its trajectory is still the truth of its own
  // state (f_contact from its penetration), not the sensor's.
  const Scenario ideal = pressing();
  Listening controller(ideal);
  Recorder truth;
  (void)Simulator(ideal).simulate(controller, &truth);
  for (std::size_t k = 0; k < truth.samples.size(); ++k) {
    ASSERT_EQ(bits(controller.given[k].f_contact_N), bits(truth.samples[k].contact.normal_force_N));
    ASSERT_EQ(bits(truth.samples[k].f_measured_N), bits(truth.samples[k].contact.normal_force_N));
  }
  const Scenario s = sampled();
  Recorder delayed;
  Listening other(s);
  (void)Simulator(s).simulate(other, &delayed);
  const double k_e = s.plant.surface.stiffness_N_per_m;
  for (const Sample& x : delayed.samples) {
    if (x.contact.penetration_m > 0.0) {
      ASSERT_EQ(bits(x.contact.normal_force_N), bits(k_e * x.contact.penetration_m));
    }
  }
}

TEST(SensorStage, ItsParametersAreRefusedAtTheirKeysWhenNotWholeTicks) {
  const auto issue = [](std::vector<std::string> sets) {
    Scenario s = io::load_scenario(*io::builtin_source("paper-force"), {});
    // Set in C++, past the reader, to reach check_scenario itself.
    for (const std::string& set : sets) {
      if (set == "model") s.sensors.model = SensorModel::kSampledForce;
      if (set == "period") s.sensors.force_sample_period_s = 0.0025;
      if (set == "delay") s.sensors.force_delay_s = 0.0105;
      if (set == "long") s.sensors.force_delay_s = 0.5;
    }
    const std::optional<ScenarioIssue> i = check_scenario(s);
    return i ? i->key + ": " + i->message : std::string("accepted");
  };
  EXPECT_EQ(issue({"model"}), "accepted");
  EXPECT_EQ(issue({"model", "period"}).rfind("sensors.force_sample_period: expected a positive integer multiple of physics_dt", 0), 0u);
  EXPECT_EQ(issue({"model", "delay"}).rfind("sensors.force_delay: expected 0 or an integer multiple of physics_dt", 0), 0u);
  EXPECT_EQ(issue({"model", "long"}).rfind("sensors.force_delay: expected at most 62 force_sample_period", 0), 0u);
  EXPECT_EQ(issue({"delay"}).rfind("sensors.force_delay: used by sensors.model sampled_force only", 0), 0u);
  // The reader reports the same at the key's place.
  try {
    (void)io::load_scenario(*io::builtin_source("paper-force"),
                            {"sensors.model=sampled_force", "sensors.force_delay=0.0105"});
    ADD_FAILURE() << "accepted a delay of 10.5 ticks";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("sensors.force_delay"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace quadforce
