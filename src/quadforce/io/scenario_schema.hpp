// The scenario schema, written once: for each parameter struct, a table of its YAML keys with
// unit, default, accepted range or choices and one doc line. The YAML reader, the writer of
// scenario.yaml, `quadforce schema` and the key tables of docs/scenario-format.md all come
// from these tables.
//
// Defaults are not written here: every default is the initialiser of the core struct, and the
// schema reads it from a default-constructed Scenario. So `Scenario{}` carries what an absent
// key gives. Two kinds of default are not a value of Scenario{}: a required key (required =
// true; the struct's value is only what C++ code gets), and a default that is another key's
// resolved value (default_from = "control_dt").
//
// Adding a key: one field in the core struct, one entry in the table of its section in
// scenario_schema.cpp (and, if it relates to other keys, a check after the read in
// scenario_yaml.cpp).
//
// One mapping is not in these tables: `controller.params` (FieldKind::kKindParams), whose keys
// are the parameters that the kind named by `controller.kind` registered with its factory
// (kinds/controller_registry.hpp, sim/controller_params.hpp). The reader, the writer and the
// printers below take its keys from the registry; a kind adds its keys there, not here.
#pragma once

#include <functional>
#include <limits>
#include <optional>
#include <utility>
#include <string>
#include <string_view>
#include <vector>

#include "quadforce/sim/scenario.hpp"

namespace quadforce::io {

/// Accepted interval of a number (or of each element of a vec3).
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  /// For messages: "a number in (0, 1000)", "a number >= 0", "a finite number".
  std::string describe() const;
  /// For tables: "(0, 1000)", "≥ 0", "any".
  std::string interval() const;
};

enum class FieldKind {
  kNumber,    ///< a finite number in `range`
  kLimit,     ///< a number in `range`, or null for no bound (the value `none`, +-inf)
  kVec3,      ///< a list of exactly 3 numbers, each in `range`; a unit vector if `unit_vector`
  kText,      ///< a string scalar; one of `choices()` if that is set
  kChoice,    ///< one of the names `choices()` (an enum of the core)
  kSchedule,  ///< a number, or a mapping {initial, changes} (docs/scenario-format.md#schedules)
  kSection,   ///< a mapping of the keys of `table`
  /// A mapping of the parameters of the registered controller kind that the scenario's
  /// controller.kind names (`controller.params`): each a number in its declared range.
  kKindParams,
  /// A list of up to `max_items` mappings, each of the keys of `table` (`environment.planes`);
  /// item i's keys are KEY[i].NAME in messages, --set and --param.
  kList,
};

struct SchemaTable;

/// One key. The accessors act on the object of the table that holds the field (type-erased;
/// scenario_schema.cpp builds them type-safely from the struct).
struct SchemaField {
  std::string key;
  FieldKind kind = FieldKind::kNumber;
  /// SI unit ("m/s^2"); in a table shared by several sections "{}" stands for the section's
  /// `section_unit` (the PID gains). Empty for none.
  std::string unit;
  /// More words for error messages: "x, y, z in the world frame" for a vec3's components, or a
  /// remark after the unit ("a heavier value suggests grams").
  std::string hint;
  std::string doc;   ///< one line: what the key means
  Range range;       ///< kNumber, kLimit and each element of kVec3
  bool required = false;     ///< no default: absence is an error
  bool unit_vector = false;  ///< kVec3: norm 1 within 1e-9
  double none = 0.0;         ///< kLimit: the value that null (or absence) stands for
  std::string default_from;  ///< the key path whose resolved value is the default
  std::string default_note;  ///< the default in words where it is not a value (docs only)
  std::string relation;      ///< accepted beyond the range, checked after the read (docs only)

  std::function<double(const void*)> get_number;             ///< kNumber, kLimit
  std::function<void(void*, double)> set_number;             ///< kNumber, kLimit
  std::function<Vec3(const void*)> get_vec3;                 ///< kVec3
  std::function<void(void*, const Vec3&)> set_vec3;         ///< kVec3
  std::function<std::string&(void*)> text;                   ///< kText
  std::function<std::vector<std::string>()> choices;         ///< kChoice, kText (optional)
  std::function<std::string(const void*)> get_choice;        ///< kChoice
  std::function<bool(void*, std::string_view)> set_choice;   ///< kChoice: false if no such name
  std::function<Schedule&(void*)> schedule;                  ///< kSchedule
  std::function<ControllerParamValues&(void*)> kind_params;  ///< kKindParams: the values
  std::function<const std::string&(void*)> kind_of_params;  ///< kKindParams: their kind
  const SchemaTable* table = nullptr;                        ///< kSection, kList (an item's)
  std::function<void*(void*)> child;                         ///< kSection: the table's object
  std::function<std::size_t(const void*)> list_size;         ///< kList: how many items
  std::function<void(void*, std::size_t)> list_resize;       ///< kList: new items take defaults
  std::function<void*(void*, std::size_t)> list_item;        ///< kList: item i's object
  std::size_t max_items = 0;                                 ///< kList
  bool flow = false;          ///< kSection: written on one line ({kp: 30, ki: 0.1, ...})
  std::string section_unit;   ///< kSection: what "{}" in the table's units stands for

  /// `unit` with "{}" replaced by `section_unit`.
  std::string unit_in(std::string_view section_unit) const;
};

/// The keys of one mapping, in the order scenario.yaml writes them.
struct SchemaTable {
  std::string name;  ///< the core struct whose fields it describes ("VehicleParams")
  std::vector<SchemaField> fields;
  /// The keys sorted and joined by ", ", as error messages list them.
  std::string key_list;

  const SchemaField* find(std::string_view key) const;
};

/// The accepted interval of a controller kind's parameter.
Range controller_param_range(const ControllerParam& param);

/// The top level of a scenario file (its object is a Scenario).
const SchemaTable& scenario_schema();

/// The field at a dotted key path ("force_control.filter.a", "environment.planes[0].stiffness")
/// and the object of its table within `scenario`; nullptr if there is no such key (or no such
/// item).
const SchemaField* find_field(std::string_view path, Scenario& scenario, void** object);

/// "NAME[I]" split into NAME and I; nullopt for a key without an index.
std::optional<std::pair<std::string_view, std::size_t>> indexed_key(std::string_view key);


/// The schema as plain text, one key a line (`quadforce schema`); under controller.params, each
/// registered kind with its description and its parameters.
std::string schema_text();

/// The schema as the Markdown tables of docs/scenario-format.md, one per top-level section, each
/// between <!-- schema:begin NAME --> and <!-- schema:end NAME --> (`quadforce schema
/// --markdown`).
std::string schema_markdown();

/// The names of the blocks schema_markdown() holds, and one block with its markers.
std::vector<std::string> schema_markdown_blocks();
std::string schema_markdown_block(const std::string& name);

}  // namespace quadforce::io
