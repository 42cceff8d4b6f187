// The step loop allocates nothing: every operator new in this test binary is counted, and a
// whole episode (after its setup) must add none.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "quadforce/control/admittance_filter.hpp"
#include "quadforce/engine/episode_batch.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/paper_controller_params.hpp"
#include "quadforce/engine/simulator.hpp"

namespace {
std::atomic<long long> g_allocations{0};
}  // namespace

// Counting replacements of the global allocation functions (this executable only).
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace quadforce {
namespace {

/// paper-force's physics and controllers, built in code (this suite links the core only).
Scenario pressing_scenario() {
  Scenario s;
  s.name = "alloc";
  s.time = TimeSettings{12.0, 0.001, 0.001, 0.001};
  s.references.z_m = Schedule(4.98, {{10.0, 5.0, 0.0}});
  s.references.yaw_rad = Schedule(0.0, {{10.5, 1.0, 1.0}});
  s.references.force_N = Schedule(5.0);
  s.gains.altitude = PidGains{30.0, 0.1, 30.0};
  s.gains.roll = s.gains.pitch = PidGains{10.0, 0.0, 4.0};
  s.gains.yaw = PidGains{20.0, 0.0, 4.0};
  s.force_control.mode = ForceControlMode::kForceError;
  s.initial.position_W_m = Vec3(0.0, 0.0, 4.9);
  return s;
}

TEST(NoAllocation, AWholeEpisodeWithOutputOffAllocatesNothing) {
  const Scenario s = pressing_scenario();
  const Simulator sim(s);
  PaperController commander(paper_controller_params(s));
  const long long before = g_allocations.load();
  const RunSummary r = sim.run(commander, nullptr);
  const long long during = g_allocations.load() - before;
  ASSERT_TRUE(r.contact_time_s.has_value());  // the contact branch ran too
  EXPECT_EQ(during, 0) << during << " allocations in " << r.physics_steps << " steps";
}

TEST(NoAllocation, SteppingAndRestartingTheEpisodesOfABatchAllocatesNothing) {
  const std::vector<Scenario> scenarios(6, pressing_scenario());  // two groups of lanes
  EpisodeBatch batch(scenarios, BatchAction::kForceSetpoint,
                     controller_registry().compiled_law("paper"));
  const std::vector<double> f_d(6, 5.0);
  const long long before = g_allocations.load();
  for (int k = 0; k < 11000; ++k) {
    if (k == 10500) batch.reset(4);  // in contact: every lane's law and filter running
    batch.step(f_d);
  }
  const long long during = g_allocations.load() - before;
  ASSERT_GT(batch.signals(0).measured.f_contact_N, 0.0);  // the contact branch ran too
  EXPECT_EQ(batch.signals(4).tick, 500);
  EXPECT_EQ(during, 0) << during << " allocations in 11000 steps of 6 episodes";
}

TEST(NoAllocation, ABatchOfFourAllocatesTheSameForAnyLength) {
  // simulate_lanes allocates its result vector up front, never per step: a batch
  // of 12 s episodes allocates exactly what a batch of 1 s episodes does.
  const auto allocations_of = [](double duration_s) {
    Scenario s = pressing_scenario();
    s.time.duration_s = duration_s;
    const std::vector<Simulator> sims(4, Simulator(s));
    std::vector<const Simulator*> sim_pointers;
    for (std::size_t i = 0; i < 4; ++i) sim_pointers.push_back(&sims[i]);
    const CompiledLaw& law = *controller_registry().compiled_law("paper");
    const long long before = g_allocations.load();
    const std::vector<BatchRunResult> results = law.simulate_lanes(sim_pointers);
    const long long during = g_allocations.load() - before;
    for (const BatchRunResult& r : results) EXPECT_FALSE(r.diverged);
    return during;
  };
  const long long short_batch = allocations_of(1.0);
  EXPECT_EQ(allocations_of(12.0), short_batch);
  EXPECT_LE(short_batch, 1);  // the result vector
}

TEST(NoAllocation, TheCounterSeesAllocations) {
  // Guards the test above against a counter that counts nothing.
  const long long before = g_allocations.load();
  std::vector<double>* v = new std::vector<double>(10);
  delete v;
  EXPECT_GE(g_allocations.load() - before, 2);
}

TEST(NoAllocation, ControllerAndFilterUpdatesAllocateNothing) {
  const Scenario s = pressing_scenario();
  PaperController commander(paper_controller_params(s));
  AdmittanceFilter filter(AdmittanceParams{1.0, 400.0, 1.0}, 0.001);
  ControllerInput in;
  in.f_contact_N = 1.0;
  ControllerOutput out;
  const long long before = g_allocations.load();
  for (int i = 0; i < 1000; ++i) {
    in.t_s = i * 0.001;
    commander.update(in, 0.001, out);
    filter.step(1.0);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(NoAllocation, AGeometricEpisodeAndItsUpdatesAllocateNothing) {
  // controller.kind geometric pressing the ceiling through its force loop along the normal.
  Scenario s;
  s.name = "alloc-geometric";
  s.time = TimeSettings{6.0, 0.001, 0.001, 0.001};
  s.controller_kind = "geometric";
  s.controller_params = defaults_of(controller_registry().params("geometric"));
  s.references.z_m = Schedule(4.9, {{1.0, 5.01, 1.0}});
  s.references.force_N = Schedule(5.0);
  s.force_control.mode = ForceControlMode::kForceError;
  s.force_control.filter = AdmittanceParams{1.0, 20.0, 0.0};
  s.initial.position_W_m = Vec3(0.0, 0.0, 4.9);
  const std::unique_ptr<Controller> commander = controller_registry().make(s);
  const Simulator sim(s);
  long long before = g_allocations.load();
  const RunSummary r = sim.run(*commander, nullptr);
  long long during = g_allocations.load() - before;
  ASSERT_TRUE(r.contact_time_s.has_value());
  EXPECT_EQ(during, 0) << during << " allocations in " << r.physics_steps << " steps";
  ControllerInput in;
  in.f_contact_N = 1.0;
  ControllerOutput out;
  before = g_allocations.load();
  for (int i = 0; i < 1000; ++i) {
    in.t_s = i * 0.001;
    commander->update(in, 0.001, out);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace quadforce
