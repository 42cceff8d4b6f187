// Every committed fuzz input (fuzz/corpus/NAME and fuzz/regressions/NAME) through the entry
// point its harness fuzzes, in the ordinary build and compiler: each gives a result or the
// API's documented error, never another exception. An input that once found a bug is kept in
// fuzz/regressions/NAME (see fuzz/README.md), so that the bug stays fixed in every build.
#include <gtest/gtest.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <string>
#include <typeinfo>
#include <vector>

#include "trajectory_fuzz.hpp"
#include "quadforce/io/builtin_scenarios.hpp"
#include "quadforce/io/rotor_inputs_csv.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/sweep/param_spec.hpp"
#include "quadforce/sweep/sweep_file.hpp"
#include "quadforce/tune/expression.hpp"
#include "quadforce/tune/metric_value.hpp"
#include "quadforce/tune/tune.hpp"
#include "support/command_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using quadforce::io::ScenarioError;
using quadforce::sweep::SweepError;

/// The inputs of harness `name`: its corpus (which must not be empty) and its regressions.
std::vector<fs::path> inputs_of(const std::string& name) {
  const fs::path fuzz = fs::path(QUADFORCE_SOURCE_DIR) / "fuzz";
  std::vector<fs::path> files;
  for (const char* kind : {"corpus", "regressions"}) {
    const fs::path dir = fuzz / kind / name;
    if (!fs::is_directory(dir)) continue;
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  EXPECT_TRUE(fs::is_directory(fuzz / "corpus" / name)) << "no fuzz/corpus/" << name;
  return files;
}

/// Runs `body` on the text of every input of `name`; the exception types Allowed... are its
/// documented errors, any other is a failure naming the input.
template <class... Allowed, class Body>
void each_input_gives_only(const std::string& name, Body&& body) {
  const std::vector<fs::path> files = inputs_of(name);
  EXPECT_FALSE(files.empty()) << "fuzz/corpus/" << name << " is empty";
  for (const fs::path& file : files) {
    const std::string text = quadforce::testing_support::read_file(file);
    try {
      body(text);
    } catch (const std::exception& e) {
      if (!(... || (dynamic_cast<const Allowed*>(&e) != nullptr))) {
        ADD_FAILURE() << file << ": an undocumented " << typeid(e).name() << ": " << e.what();
      }
    } catch (...) {
      ADD_FAILURE() << file << ": an exception that is no std::exception";
    }
  }
}

TEST(FuzzInputs, ScenarioLoader) {
  each_input_gives_only<ScenarioError>("scenario", [](const std::string& text) {
    quadforce::io::load_scenario({"fuzz.yaml", text, "fuzz"});
  });
}

TEST(FuzzInputs, SetOverrideOnEveryBuiltin) {
  for (const quadforce::io::BuiltinScenario& b : quadforce::io::builtin_scenarios()) {
    SCOPED_TRACE(b.name);
    each_input_gives_only<ScenarioError>("set_override", [&](const std::string& text) {
      quadforce::io::load_scenario(*quadforce::io::builtin_source(b.name), {text});
    });
  }
}

TEST(FuzzInputs, SweepParamShardAndCount) {
  each_input_gives_only<SweepError>("sweep_spec", [](const std::string& text) {
    quadforce::sweep::parse_param(text);
  });
  each_input_gives_only<SweepError>("sweep_spec", [](const std::string& text) {
    quadforce::sweep::parse_shard(text, "--shard");
  });
  each_input_gives_only<SweepError>("sweep_spec", [](const std::string& text) {
    quadforce::sweep::parse_count(text, 1, 1000, "--samples");
  });
}

TEST(FuzzInputs, RotorInputCsv) {
  each_input_gives_only<quadforce::io::InputError>("rotor_csv", [](const std::string& text) {
    quadforce::io::parse_rotor_inputs(text, "fuzz.csv");
  });
}

TEST(FuzzInputs, SweepFile) {
  each_input_gives_only<>("sweep_file",
                          [](const std::string& text) { quadforce::sweep::is_sweep_file(text); });
  each_input_gives_only<SweepError, ScenarioError>("sweep_file", [](const std::string& text) {
    quadforce::sweep::parse_sweep_yaml(text, "fuzz/sweep.yaml");
  });
}

TEST(FuzzInputs, TrajectoryCsvAndNpy) {
  using quadforce::io::FileReadError;
  for (const char* kind : {"csv", "npy"}) {
    SCOPED_TRACE(kind);
    const auto parse = std::string(kind) == "csv" ? &quadforce::io::parse_trajectory_csv
                                                  : &quadforce::io::parse_trajectory_npy;
    each_input_gives_only<FileReadError, std::invalid_argument>(
        std::string("trajectory_") + kind, [&](const std::string& bytes) {
          quadforce::fuzz::trajectory_reader_body(bytes, parse);
        });
  }
}

TEST(FuzzInputs, TuneExpression) {
  using quadforce::tune::TuneError;
  each_input_gives_only<TuneError>("expression", [](const std::string& text) {
    const quadforce::tune::Expression e(text, "--objective", quadforce::tune::metric_names());
    (void)e.evaluate(std::vector<double>(e.used().size(), 1.0));
  });
  each_input_gives_only<TuneError>("expression", [](const std::string& text) {
    quadforce::tune::parse_constraint(text);
  });
}

}  // namespace
