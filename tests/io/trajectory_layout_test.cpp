// The trajectory's layout (io/trajectory_columns.hpp): the core columns alone for the paper's
// scenarios (their files keep their bytes), the groups a scenario's features add, every layout
// written and read back bit for bit as CSV and NPY, files whose columns are not a layout or not
// their scenario's refused, and the columns' meaning checked by Newton's second law on a run
// that presses a wall with friction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "quadforce/engine/simulator.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/files.hpp"
#include "quadforce/io/run_files.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/io/trajectory_csv.hpp"
#include "quadforce/io/trajectory_npy.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/model/math.hpp"

namespace quadforce {
namespace {

Scenario builtin(const char* name) { return io::load_scenario(*io::builtin_source(name)); }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

/// A sample whose every column has its own value (the core's and every group's), k apart.
Sample distinct_sample(double k) {
  Sample s;
  s.t_s = 0.001 * k;
  s.state.p_W_m = Vec3(1.0 + k, 2.0, 3.0);
  s.state.rotor_thrust_N = Vec4(2.0, 2.25, 2.5, 2.75);
  s.contact.normal_force_N = 4.5 + k;
  s.contact.penetration_m = 0.0045;
  s.contact.force_tangential_W_N = Vec3(0.1, -0.2, 0.3 * k);
  for (int j = 0; j < 4; ++j) s.control.U[j] = 0.5 * j + k;  // NaN by default
  s.references.x_m = 0.125 + k;
  s.references.y_m = -0.375;
  for (std::size_t i = 0; i < kMaxPlanes; ++i) {
    const double p = static_cast<double>(i + 1);
    s.contact.planes_normal_force_N[i] = 10.0 * p + k;
    s.contact.planes_penetration_m[i] = -0.01 * p;
    s.contact.planes_force_tangential_W_N[i] = Vec3(p, -p, 1.0 / 3.0 + k);
  }
  return s;
}

TEST(TrajectoryLayout, ThePapersScenariosHaveTheCoreColumnsAlone) {
  for (const char* name : {"paper-altitude", "paper-force", "paper-force-damped", "force-robust"}) {
    const io::TrajectoryLayout layout = io::trajectory_layout(builtin(name));
    EXPECT_EQ(layout, io::TrajectoryLayout{}) << name;
    EXPECT_EQ(layout.column_count(), io::kTrajectoryColumnCount) << name;
    EXPECT_EQ(io::trajectory_csv_header(layout), io::trajectory_csv_header()) << name;
  }
}

TEST(TrajectoryLayout, AScenariosFeaturesAddTheirGroupsInOrder) {
  // Position hold, friction at the ceiling and a ground: all three groups.
  const io::TrajectoryLayout offset = io::trajectory_layout(builtin("press-offset-tool"));
  EXPECT_EQ(offset, (io::TrajectoryLayout{true, true, 1}));
  const std::string core = io::trajectory_csv_header();
  EXPECT_EQ(io::trajectory_csv_header(offset),
            core + ",x_ref,y_ref,f_t_x,f_t_y,f_t_z,plane0_f_contact,plane0_penetration,"
                   "plane0_f_t_x,plane0_f_t_y,plane0_f_t_z");
  // The geometric kind's references.x (set), the wall's friction, the ground.
  EXPECT_EQ(io::trajectory_layout(builtin("wall-press")), (io::TrajectoryLayout{true, true, 1}));
  // A frictionless ceiling over a ground, no horizontal references: the ground's group alone.
  EXPECT_EQ(io::trajectory_layout(builtin("take-off-and-land")),
            (io::TrajectoryLayout{false, false, 1}));
  // Three planes, three groups, in the planes' order.
  Scenario s = builtin("paper-force");
  s.plant.planes.resize(3);
  EXPECT_EQ(io::trajectory_column_names(",", io::trajectory_layout(s)),
            core + ",plane0_f_contact,plane0_penetration,plane0_f_t_x,plane0_f_t_y,plane0_f_t_z,"
                   "plane1_f_contact,plane1_penetration,plane1_f_t_x,plane1_f_t_y,plane1_f_t_z,"
                   "plane2_f_contact,plane2_penetration,plane2_f_t_x,plane2_f_t_y,plane2_f_t_z");
}

TEST(TrajectoryLayout, EveryLayoutReadsBackBitForBitAsCsvAndNpy) {
  const std::vector<io::TrajectoryLayout> layouts = io::trajectory_layouts();
  ASSERT_EQ(layouts.size(), 2u * 2u * (kMaxPlanes + 1));
  EXPECT_EQ(layouts.front(), io::TrajectoryLayout{});
  for (const io::TrajectoryLayout& layout : layouts) {
    const std::string label = io::trajectory_column_names(",", layout);
    io::TrajectoryCsv csv(2, layout);
    io::TrajectoryNpy npy(2, layout);
    const std::vector<Sample> samples{distinct_sample(0.0), distinct_sample(1.0)};
    for (const Sample& s : samples) {
      csv.on_sample(s);
      npy.on_sample(s);
    }
    const io::TrajectoryTable from_csv = io::parse_trajectory_csv(csv.view(), "t.csv");
    const io::TrajectoryTable from_npy = io::parse_trajectory_npy(npy.file(), "t.npy");
    const std::vector<io::TrajectoryColumn> columns = layout.columns();
    for (const io::TrajectoryTable* t : {&from_csv, &from_npy}) {
      EXPECT_EQ(t->layout, layout) << label;
      ASSERT_EQ(t->rows, 2u) << label;
      ASSERT_EQ(t->columns(), columns.size()) << label;
      for (std::size_t r = 0; r < 2; ++r) {
        for (std::size_t c = 0; c < columns.size(); ++c) {
          EXPECT_EQ(t->at(r, c), columns[c].value(samples[r])) << label << " " << columns[c].name;
          EXPECT_EQ(t->find(columns[c].name), c);
        }
      }
    }
    EXPECT_EQ(npy.size_bytes(), io::TrajectoryNpy::memory_bytes(2, layout)) << label;
  }
}

TEST(TrajectoryLayout, ReadersRefuseColumnsThatAreNoLayout) {
  const std::string core = io::trajectory_csv_header();
  // An unknown column, and a plane's group without the planes before it.
  for (const std::string& header :
       {core + ",bogus",
        core + ",plane1_f_contact,plane1_penetration,plane1_f_t_x,plane1_f_t_y,plane1_f_t_z",
        core + ",y_ref,x_ref"}) {
    EXPECT_NE(error_of([&] { io::parse_trajectory_csv(header + "\n", "t.csv"); })
                  .find("t.csv:1: expected the header row t,x,y,z"),
              std::string::npos)
        << header;
  }
  // An NPY header for a field list quadforce does not write.
  std::string npy = io::trajectory_npy_header(1, io::TrajectoryLayout{false, true, 0});
  npy.replace(npy.find("f_t_x"), 5, "f_t_w");
  npy += std::string(io::TrajectoryLayout{false, true, 0}.row_bytes(), '\0');
  EXPECT_NE(error_of([&] { io::parse_trajectory_npy(npy, "t.npy"); })
                .find("t.npy: expected a header that quadforce writes"),
            std::string::npos);
}

TEST(TrajectoryLayout, ATableIsCheckedAgainstItsScenariosLayout) {
  io::TrajectoryCsv csv(1);  // the core alone
  csv.on_sample(distinct_sample(0.0));
  const io::TrajectoryTable t = io::parse_trajectory_csv(csv.view(), "t.csv");
  EXPECT_NO_THROW(t.check(builtin("paper-force")));
  EXPECT_NE(error_of([&] { t.check(builtin("press-offset-tool")); })
                .find("the trajectory's columns are not those of a run of its scenario: "
                      "expected 42 columns"),
            std::string::npos);
}

/// Newton's second law from the trajectory's columns alone, over each physics step (output at
/// every tick): m (v[r+1] - v[r]) / dt against gravity, the rotors' thrust along z_B (F_F + F_B +
/// F_R + F_L of row r, held over the step; z_B from roll, pitch, yaw) and each surface's force,
/// f_contact along its normal plus its friction columns, the attitude and the contact taken as
/// the mean of the step's two ends (the trapezoid rule). Any sign or frame error in the contact
/// columns shows as a force of their size.
TEST(TrajectoryLayout, TheContactColumnsAreTheForcesThatMoveTheVehicle) {
  // A tool that grips (mu 2): a sliding tool drags its friction anchor at the end of each step,
  // so that the friction recorded at a step's end is not the one the step integrated with
  // (k_t times the step's slip apart, 10000 N/m x 0.2 um = 2 mN): a model fact, not the
  // columns'. Gripping, the anchor holds and the trapezoid holds too.
  Scenario s = builtin("wall-press");
  s.time.duration_s = 12.0;
  s.plant.surface.friction.mu_static = 2.0;
  s.plant.surface.friction.mu_kinetic = 2.0;
  const std::unique_ptr<Controller> c = controller_registry().make(s);
  const Simulator sim(s);
  io::TrajectoryCsv csv(io::trajectory_samples(sim.ticks()), io::trajectory_layout(s));
  controller_registry().simulate(sim, *c, &csv);
  const io::TrajectoryTable t = io::parse_trajectory_csv(csv.view(), "wall.csv");
  t.check(s);
  const auto col = [&](const char* name) { return t.find(name).value(); };
  const double dt = s.time.output_dt_s;
  const double m = s.plant.vehicle.mass_kg;
  const Vec3 n_wall = s.plant.surface.normal_W;
  const Vec3 n_ground = s.plant.planes.at(0).normal_W;
  double largest_friction_N = 0.0;
  double largest_residual_N = 0.0;
  std::size_t in_contact = 0;
  const auto vec = [&](std::size_t r, const char* x, const char* y, const char* z) {
    return Vec3(t.at(r, col(x)), t.at(r, col(y)), t.at(r, col(z)));
  };
  // The contact forces of row r: the wall's and the ground's, each its parts.
  const auto contact = [&](std::size_t r) -> Vec3 {
    return n_wall * t.at(r, col("f_contact")) + vec(r, "f_t_x", "f_t_y", "f_t_z") +
           n_ground * t.at(r, col("plane0_f_contact")) +
           vec(r, "plane0_f_t_x", "plane0_f_t_y", "plane0_f_t_z");
  };
  const auto z_B = [&](std::size_t r) -> Vec3 {
    return rotation_of(quaternion_from_euler(
                           {t.at(r, col("roll")), t.at(r, col("pitch")), t.at(r, col("yaw"))}))
        .col(2);
  };
  for (std::size_t r = 0; r + 1 < t.rows; ++r) {
    const Vec3 ma = m * (vec(r + 1, "vx", "vy", "vz") - vec(r, "vx", "vy", "vz")) / dt;
    const double thrust_N =
        t.at(r, col("F_F")) + t.at(r, col("F_B")) + t.at(r, col("F_R")) + t.at(r, col("F_L"));
    const Vec3 sum = 0.5 * (z_B(r) + z_B(r + 1)) * thrust_N + 0.5 * (contact(r) + contact(r + 1)) -
                     Vec3(0, 0, m * s.plant.gravity_m_s2);
    // Stick and slip switch the friction within a step, where the trapezoid does not hold:
    // judged where the force is smooth (its change over the step below 10 mN).
    const Vec3 friction = vec(r, "f_t_x", "f_t_y", "f_t_z");
    if (!(t.at(r, col("f_contact")) > 0.0) ||
        (contact(r + 1) - contact(r)).norm() > 1e-2) {
      continue;
    }
    ++in_contact;
    largest_friction_N = std::max(largest_friction_N, friction.norm());
    largest_residual_N = std::max(largest_residual_N, (sum - ma).norm());
  }
  std::printf("wall-press columns: %zu samples in contact, friction up to %.4f N, "
              "|sum F - m a| up to %.3g N\n",
              in_contact, largest_friction_N, largest_residual_N);
  ASSERT_GT(in_contact, 1000u);
  // Friction carries a real part of the load (gravity along the wall), far above the residual.
  EXPECT_GT(largest_friction_N, 0.05);
  // The trapezoid against the RK4 step that made the velocities: 1.7 mN measured, where the
  // friction turns fastest. The bound, 5 mN, is a hundredth of the friction checked: a sign or
  // frame error in the friction columns would leave twice the friction, one in the normal
  // columns twice the 5 N press.
  EXPECT_LT(largest_residual_N, 5e-3);
}

}  // namespace
}  // namespace quadforce
