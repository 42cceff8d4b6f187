// The scenario schema is the one description of the keys: its defaults are Scenario{}'s, the
// reader and writer follow it, and docs/scenario-format.md holds the tables it generates.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "quadforce/io/scenario_schema.hpp"
#include "quadforce/io/scenario_yaml.hpp"

namespace {

using namespace quadforce;
using io::FieldKind;
using io::SchemaField;
using io::SchemaTable;

/// A scenario text with only the required keys, at the values of `s`.
std::string fmt_required(const Scenario& s) {
  std::ostringstream out;
  out.precision(17);
  out << "duration: " << s.time.duration_s << "\nphysics_dt: " << s.time.physics_dt_s
      << "\ncontrol_dt: " << s.time.control_dt_s << "\nreferences:\n  z: "
      << s.references.z_m.initial_value() << "\n";
  return out.str();
}

/// Calls check(path, field) for every key of the schema, depth first.
template <class Check>
void each_field(const SchemaTable& table, const std::string& prefix, Check& check) {
  for (const SchemaField& f : table.fields) {
    const std::string path = prefix.empty() ? f.key : prefix + "." + f.key;
    check(path, f);
    if (f.kind == FieldKind::kSection) each_field(*f.table, path, check);
  }
}

TEST(ScenarioSchema, AScenarioWithOnlyTheRequiredKeysIsScenarioDefaults) {
  // The required keys, given the values C++ gets from Scenario{}: everything else must then
  // come out as Scenario{} has it, because the reader takes each default from there.
  Scenario defaults;
  defaults.name = "defaults";
  const std::string text = fmt_required(defaults);
  const Scenario loaded = io::load_scenario(io::ScenarioSource{"test.yaml", text, "defaults"});
  EXPECT_EQ(io::scenario_to_yaml(loaded), io::scenario_to_yaml(defaults)) << text;
}

TEST(ScenarioSchema, EveryKeyIsDocumentedAndEveryDependentDefaultNamesANumber) {
  Scenario s;
  int keys = 0;
  const auto check = [&](const std::string& path, const SchemaField& f) {
    ++keys;
    EXPECT_FALSE(f.doc.empty()) << path << " has no doc line";
    if (f.kind == FieldKind::kNumber || f.kind == FieldKind::kLimit ||
        f.kind == FieldKind::kVec3 || f.kind == FieldKind::kSchedule) {
      EXPECT_FALSE(f.unit.empty()) << path << " has no unit";
    }
    if (!f.default_from.empty()) {
      void* object = nullptr;
      const SchemaField* from = io::find_field(f.default_from, s, &object);
      ASSERT_NE(from, nullptr) << path << ": default_from names no key: " << f.default_from;
      EXPECT_TRUE(from->kind == FieldKind::kNumber && f.kind == FieldKind::kNumber)
          << path << " defaults to " << f.default_from << ", which must be a number as it is";
    }
  };
  each_field(io::scenario_schema(), "", check);
  EXPECT_GT(keys, 50);
}

TEST(ScenarioSchema, DependentDefaultsFollowTheKeyTheyNameAfterOverrides) {
  const std::string text = fmt_required(Scenario{});
  const Scenario s = io::load_scenario(
      io::ScenarioSource{"test.yaml", text, "t"},
      {"control_dt=0.002", "environment.surface.distance=3.5", "environment.surface.stiffness=200"});
  EXPECT_EQ(s.time.output_dt_s, 0.002);
  EXPECT_EQ(s.force_control.assumed_ceiling_height_m, 3.5);
  EXPECT_EQ(s.force_control.assumed_stiffness_N_per_m, 200.0);
}

TEST(ScenarioSchema, DocsTablesAreTheGeneratedOnes) {
  std::ifstream in(std::string(QUADFORCE_SOURCE_DIR) + "/docs/scenario-format.md");
  ASSERT_TRUE(in) << "cannot read docs/scenario-format.md";
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string docs = buffer.str();
  for (const std::string& name : io::schema_markdown_blocks()) {
    const std::string block = io::schema_markdown_block(name);
    const std::string begin = "<!-- schema:begin " + name + " -->";
    const std::string end = "<!-- schema:end " + name + " -->\n";
    const auto from = docs.find(begin);
    const auto to = docs.find(end, from);
    ASSERT_TRUE(from != std::string::npos && to != std::string::npos)
        << "docs/scenario-format.md lacks the block " << begin << " ... " << end
        << "; regenerate the tables with scripts/update-schema-docs.sh (it splices the output of "
           "`quadforce schema --markdown` into the docs)";
    EXPECT_EQ(docs.substr(from, to + end.size() - from), block)
        << "docs/scenario-format.md's table " << name << " differs from the schema; regenerate it "
        << "with scripts/update-schema-docs.sh (the output of `quadforce schema --markdown`)";
  }
}

}  // namespace
