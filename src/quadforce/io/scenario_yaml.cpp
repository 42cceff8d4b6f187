#include "quadforce/io/scenario_yaml.hpp"

#include "quadforce/io/files.hpp"
#include "quadforce/io/input_limits.hpp"
#include "quadforce/io/scenario_schema.hpp"
#include "quadforce/io/yaml_bounded.hpp"
#include "quadforce/kinds/controller_registry.hpp"
#include "quadforce/kinds/scenario_check.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>

namespace quadforce::io {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Where values came from, so that a message can point at a file line or at a --set.
struct Context {
  std::string origin;
  std::map<std::string, std::string> overrides;  // key path -> the --set text

  std::string where(const std::string& path, const YAML::Node& node) const {
    // The override that set this key, or a key above it, or (for a section that only an
    // override created) a key below it.
    for (std::string p = path;;) {
      if (auto it = overrides.find(p); it != overrides.end()) {
        return "--set " + echoed_option(it->second);
      }
      const auto parent = p.find_last_of(".[");  // "a.b[2]" -> "a.b" -> "a"
      if (parent == std::string::npos) break;
      p.resize(parent);
    }
    if (!node.IsDefined() || node.Mark().line < 0) {
      for (const auto& [key, text] : overrides) {
        if (key.rfind(path + ".", 0) == 0) return "--set " + echoed_option(text);
      }
    }
    if (node.IsDefined() && node.Mark().line >= 0) {
      return fmt::format("{}:{}", origin, node.Mark().line + 1);
    }
    return origin;
  }

  [[noreturn]] void fail(const std::string& path, const YAML::Node& node,
                         const std::string& message) const {
    throw ScenarioError(fmt::format("{}: {}: {}", where(path, node), path, message));
  }
};

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string describe_node(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Scalar: return fmt::format("'{}'", echoed(n.Scalar()));
    default: return "nothing";
  }
}

const Range kAny{};
const Range kNonNegative{0.0, kInf, false, false};

/// A mapping of keys being read. finish() rejects duplicates and every key that is not in its
/// schema table (or, for a mapping without a table, that was never read).
class Section {
 public:
  Section(const Context& ctx, YAML::Node node, std::string path,
          const SchemaTable* table = nullptr)
      : ctx_(&ctx), node_(std::move(node)), path_(std::move(path)), table_(table) {
    // "section:" with nothing under it is an empty section: all its keys take their defaults.
    // Not so from --set: `--set vehicle=` would silently reset every key of the file's section.
    if (node_.IsNull() && !path_.empty() && ctx_->overrides.count(path_) != 0) {
      ctx_->fail(path_, node_,
                 fmt::format("an empty value would reset the whole section to its defaults; "
                             "set its keys one by one (--set {}.KEY=VALUE), or write --set {}={{}} "
                             "to reset it on purpose",
                             path_, path_));
    }
    if (node_.IsNull()) node_ = YAML::Node(YAML::NodeType::Undefined);
    if (node_.IsDefined() && !node_.IsMap()) {
      ctx_->fail(path_.empty() ? "(top level)" : path_, node_,
                 "expected a mapping of keys, got " + describe_node(node_));
    }
  }

  const Context& ctx() const { return *ctx_; }
  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }
  std::string path_of(const std::string& key) const { return join(path_, key); }

  /// The node under key (undefined if absent); marks the key as known.
  YAML::Node get(const std::string& key) {
    if (table_ == nullptr) known_.insert(key);
    if (!node_.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& map = node_;  // the const operator[] never adds the key
    YAML::Node n = map[key];
    if (!n.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);  // not a zombie node
    return n;
  }

  double number(const std::string& key, std::optional<double> fallback, const Range& range,
                const std::string& unit) {
    YAML::Node n = get(key);
    if (!n.IsDefined()) {
      if (!fallback) ctx_->fail(path_of(key), node_, "missing; expected " + expected(range, unit));
      return *fallback;
    }
    return to_number(n, path_of(key), range, unit);
  }

  double to_number(const YAML::Node& n, const std::string& path, const Range& range,
                   const std::string& unit) const {
    const std::optional<double> number = n.IsScalar() ? yaml_number(n.Scalar()) : std::nullopt;
    const double value = number.value_or(0.0);
    if (!number) {
      ctx_->fail(path, n, "expected " + expected(range, unit) + ", got " + describe_node(n));
    }
    if (!std::isfinite(value) || !range.contains(value)) {
      ctx_->fail(path, n, "expected " + expected(range, unit) + ", got " + echoed(n.Scalar()));
    }
    return value;
  }

  /// Rejects duplicate keys and keys that are not known here.
  void finish() const {
    if (!node_.IsDefined()) return;
    std::vector<const std::string*> seen;
    for (const auto& kv : node_) {
      const std::string& key = kv.first.Scalar();
      const std::string shown = [&] { return path_of(echoed(key)); }();  // a key may be any length
      for (const std::string* k : seen) {
        if (*k == key) ctx_->fail(shown, kv.first, "duplicate key");
      }
      seen.push_back(&key);
      const bool known = table_ != nullptr ? table_->find(key) != nullptr : known_.count(key) != 0;
      if (!known) {
        std::string names;
        if (table_ != nullptr) {
          names = table_->key_list;
        } else {
          for (const std::string& k : known_) names += (names.empty() ? "" : ", ") + k;
        }
        ctx_->fail(shown, kv.first,
                   fmt::format("unknown key '{}'; the keys here are: {}", echoed(key), names));
      }
    }
  }

  static std::string expected(const Range& range, const std::string& unit) {
    return unit.empty() ? range.describe() : range.describe() + " (" + unit + ")";
  }

 private:
  const Context* ctx_;
  YAML::Node node_;
  std::string path_;
  const SchemaTable* table_;
  std::set<std::string> known_;
};

/// Reads the schedule under key into `out`; leaves `out` as it is if the key is absent and not
/// required.
void read_schedule(Section& parent, const std::string& key, bool required,
                   const std::string& unit, Schedule& out) {
  YAML::Node n = parent.get(key);
  const Context& ctx = parent.ctx();
  const std::string path = parent.path_of(key);
  if (!n.IsDefined()) {
    if (required) {
      ctx.fail(path, parent.node(), "missing; expected a number (" + unit +
                                        ") or a mapping with initial and changes");
    }
    return;
  }
  if (n.IsScalar()) {
    out = Schedule(parent.to_number(n, path, kAny, unit));
    return;
  }

  Section s(ctx, n, path);
  const double initial = s.number("initial", std::nullopt, kAny, unit);
  std::vector<ScheduleChange> changes;
  YAML::Node list = s.get("changes");
  if (list.IsDefined() && !list.IsSequence()) {
    ctx.fail(s.path_of("changes"), list, "expected a list of {time, value, ramp}, got " +
                                             describe_node(list));
  }
  double earliest = 0.0;
  for (std::size_t i = 0; list.IsDefined() && i < list.size(); ++i) {
    Section c(ctx, list[i], fmt::format("{}.changes[{}]", path, i));
    ScheduleChange change;
    change.time_s = c.number("time", std::nullopt, kNonNegative, "s");
    change.value = c.number("value", std::nullopt, kAny, unit);
    change.ramp_duration_s = c.number("ramp", 0.0, kNonNegative, "s");
    c.finish();
    if (change.time_s < earliest) {
      ctx.fail(c.path_of("time"), list[i]["time"],
               fmt::format("expected a time >= {} s (changes in time order, each after the "
                           "previous ramp ends), got {}", earliest, change.time_s));
    }
    earliest = change.time_s + change.ramp_duration_s;
    changes.push_back(change);
  }
  s.finish();
  out = Schedule(initial, std::move(changes));
}

/// The unit as error messages give it: "kg; a heavier value suggests grams", or for a vec3
/// "world x, y, z in m".
std::string message_unit(const SchemaField& f, const std::string& section_unit) {
  const std::string unit = f.unit_in(section_unit);
  if (f.hint.empty()) return unit;
  if (f.kind == FieldKind::kVec3) return f.hint + " in " + unit;
  return unit.empty() ? f.hint : unit + "; " + f.hint;
}

std::string names_of(const SchemaField& f) {
  std::string names;
  for (const std::string& c : f.choices()) names += (names.empty() ? "" : ", ") + c;
  return names;
}

/// controller.params: the parameters of the kind the scenario names (its controller.kind, read
/// before), each from the file or a --set, else at its default. Every key that the kind does not
/// declare is refused: a key of another kind is named as such.
void read_kind_params(Section& parent, const SchemaField& f, void* object) {
  const Context& ctx = parent.ctx();
  const std::string& kind = f.kind_of_params(object);
  const ControllerRegistry& registry = controller_registry();
  const ControllerParamTable table = registry.params(kind);
  Section sec(ctx, parent.get(f.key), parent.path_of(f.key));
  const auto declared = [&](const ControllerParamTable& t, const std::string& key) {
    return std::any_of(t.begin(), t.end(),
                       [&](const ControllerParam& p) { return p.name == key; });
  };
  std::string names;
  for (const ControllerParam& p : table) names += (names.empty() ? "" : ", ") + p.name;
  if (names.empty()) names = "none";
  if (sec.node().IsDefined()) {
    std::vector<std::string> seen;
    for (const auto& kv : sec.node()) {
      const std::string& key = kv.first.Scalar();
      const std::string shown = sec.path_of(echoed(key));
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
        ctx.fail(shown, kv.first, "duplicate key");
      }
      seen.push_back(key);
      if (declared(table, key)) continue;
      std::string owners;
      for (const std::string& k : registry.kinds()) {
        if (k != kind && declared(registry.params(k), key)) {
          owners += (owners.empty() ? "" : ", ") + k;
        }
      }
      if (!owners.empty()) {
        ctx.fail(shown, kv.first,
                 fmt::format("'{}' is a parameter of controller kind {}, not of controller.kind "
                             "'{}', whose parameters are: {}",
                             echoed(key), owners, kind, names));
      }
      ctx.fail(shown, kv.first,
               fmt::format("unknown key '{}'; the parameters of controller kind '{}' are: {}",
                           echoed(key), kind, names));
    }
  }
  ControllerParamValues values;
  for (const ControllerParam& p : table) {
    values.set(p.name, sec.number(p.name, p.default_value, controller_param_range(p), p.unit));
  }
  f.kind_params(object) = std::move(values);
}

/// A kind's parameter written beside controller.kind instead of under controller.params: refused
/// as finish() would refuse it, with the place it belongs.
void refuse_misplaced_kind_params(const Section& sec, const SchemaTable& table) {
  const auto params_field =
      std::find_if(table.fields.begin(), table.fields.end(),
                   [](const SchemaField& f) { return f.kind == FieldKind::kKindParams; });
  if (params_field == table.fields.end() || !sec.node().IsDefined()) return;
  const ControllerRegistry& registry = controller_registry();
  for (const auto& kv : sec.node()) {
    const std::string& key = kv.first.Scalar();
    if (table.find(key) != nullptr) continue;
    std::string owners;
    for (const std::string& k : registry.kinds()) {
      const ControllerParamTable t = registry.params(k);
      if (std::any_of(t.begin(), t.end(),
                      [&](const ControllerParam& p) { return p.name == key; })) {
        owners += (owners.empty() ? "" : ", ") + k;
      }
    }
    if (owners.empty()) return;  // finish() refuses it, the first unknown key, as unknown
    const std::string params_path = sec.path_of(params_field->key);
    sec.ctx().fail(sec.path_of(echoed(key)), kv.first,
                   fmt::format("unknown key '{}'; it is a parameter of controller kind {}, "
                               "written under {} ({}.{}); the keys here are: {}",
                               echoed(key), owners, params_path, params_path, echoed(key),
                               table.key_list));
  }
}

/// The table-driven read: every key of `table` from `sec` into `object` (of `scenario`). An
/// absent key keeps the object's value, which is the default of the default-constructed
/// Scenario the read starts from, or takes the value of the key it defaults to.
void read_table(Section& sec, const SchemaTable& table, void* object,
                const std::string& section_unit, Scenario& scenario) {
  const Context& ctx = sec.ctx();
  for (const SchemaField& f : table.fields) {
    if (f.kind == FieldKind::kSection) {
      Section child(ctx, sec.get(f.key), sec.path_of(f.key), f.table);
      read_table(child, *f.table, f.child(object), f.section_unit, scenario);
      refuse_misplaced_kind_params(child, *f.table);
      child.finish();
      continue;
    }
    if (f.kind == FieldKind::kSchedule) {
      read_schedule(sec, f.key, f.required, message_unit(f, section_unit), f.schedule(object));
      continue;
    }
    if (f.kind == FieldKind::kKindParams) {
      read_kind_params(sec, f, object);
      continue;
    }
    if (f.kind == FieldKind::kList) {
      const YAML::Node n = sec.get(f.key);
      if (!n.IsDefined() || n.IsNull()) continue;  // absent: the default list
      const std::string path = sec.path_of(f.key);
      if (!n.IsSequence()) {
        ctx.fail(path, n, fmt::format("expected a list of at most {} mappings, got {}",
                                      f.max_items, describe_node(n)));
      }
      if (n.size() > f.max_items) {
        ctx.fail(path, n, fmt::format("expected at most {} items, got {}", f.max_items, n.size()));
      }
      f.list_resize(object, 0);
      f.list_resize(object, n.size());
      for (std::size_t i = 0; i < n.size(); ++i) {
        const std::string item_path = fmt::format("{}[{}]", path, i);
        if (!n[i].IsMap()) {
          ctx.fail(item_path, n[i], "expected a mapping of keys, got " + describe_node(n[i]));
        }
        Section item(ctx, n[i], item_path, f.table);
        read_table(item, *f.table, f.list_item(object, i), f.section_unit, scenario);
        item.finish();
      }
      continue;
    }
    const YAML::Node n = sec.get(f.key);
    if (!n.IsDefined()) {
      if (f.required) {
        const std::string what = f.kind == FieldKind::kNumber
                                     ? Section::expected(f.range, message_unit(f, section_unit))
                                     : "a value";
        ctx.fail(sec.path_of(f.key), sec.node(), "missing; expected " + what);
      }
      if (!f.default_from.empty()) {
        void* from_object = nullptr;
        const SchemaField* from = find_field(f.default_from, scenario, &from_object);
        f.set_number(object, from->get_number(from_object));  // the schema test checks it is a number
      }
      continue;
    }
    const std::string path = sec.path_of(f.key);
    switch (f.kind) {
      case FieldKind::kNumber:
        f.set_number(object, sec.to_number(n, path, f.range, message_unit(f, section_unit)));
        break;
      case FieldKind::kLimit:
        f.set_number(object, n.IsNull() ? f.none
                                        : sec.to_number(n, path, f.range,
                                                        message_unit(f, section_unit) +
                                                            ", or null for none"));
        break;
      case FieldKind::kVec3: {
        const std::string unit = message_unit(f, section_unit);
        const std::string what = "a list of 3 numbers (" + unit + ")";
        if (!n.IsSequence() || n.size() != 3) {
          ctx.fail(path, n, "expected " + what + ", got " + describe_node(n) +
                                (n.IsSequence() ? fmt::format(" of {}", n.size()) : ""));
        }
        Vec3 v;
        for (std::size_t i = 0; i < 3; ++i) {
          v[static_cast<Eigen::Index>(i)] =
              sec.to_number(n[i], fmt::format("{}[{}]", path, i), f.range, unit);
        }
        if (f.unit_vector && !(std::abs(v.norm() - 1.0) <= 1e-9)) {
          ctx.fail(path, n, fmt::format("expected a unit vector (norm 1 within 1e-9; {}), got "
                                        "[{}, {}, {}] of norm {}", unit, v.x(), v.y(), v.z(),
                                        v.norm()));
        }
        f.set_vec3(object, v);
        break;
      }
      case FieldKind::kText:
        if (!n.IsScalar()) ctx.fail(path, n, "expected a string, got " + describe_node(n));
        if (f.choices) {
          const std::vector<std::string> names = f.choices();
          if (std::find(names.begin(), names.end(), n.Scalar()) == names.end()) {
            ctx.fail(path, n, "expected one of " + names_of(f) + ", got " + describe_node(n));
          }
        }
        f.text(object) = n.Scalar();
        break;
      case FieldKind::kChoice:
        if (!n.IsScalar() || !f.set_choice(object, n.Scalar())) {
          ctx.fail(path, n, "expected one of " + names_of(f) + ", got " + describe_node(n));
        }
        break;
      case FieldKind::kSchedule:
      case FieldKind::kSection:
      case FieldKind::kKindParams:
      case FieldKind::kList: break;  // above
    }
  }
}

/// The node at a dotted key path, or the deepest defined mapping on the way to it (so that a
/// message about an absent key names the line of the section that lacks it).
YAML::Node node_at(const YAML::Node& root, const std::string& path) {
  YAML::Node node = root;
  std::size_t begin = 0;
  while (begin <= path.size()) {
    const std::size_t dot = std::min(path.find('.', begin), path.size());
    if (!node.IsMap()) return node;
    const YAML::Node& map = node;
    YAML::Node next = map[path.substr(begin, dot - begin)];
    if (!next.IsDefined()) return node;
    node = next;
    begin = dot + 1;
  }
  return node;
}

/// The relations that span keys, checked after the table-driven read.
void check_relations(const Context& ctx, const YAML::Node& root, const Scenario& s,
                     const std::string& default_name) {
  const auto fail = [&](const std::string& path, const std::string& message) {
    ctx.fail(path, node_at(root, path), message);
  };
  // The name becomes the default output directory runs/NAME: keep it a plain file name.
  const bool plain = !s.name.empty() && s.name != "." && s.name != ".." &&
                     s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789._-") == std::string::npos;
  if (!plain && root["name"].IsDefined()) {
    fail("name", fmt::format("expected a name of letters, digits, '.', '_' or '-', got '{}'",
                             echoed(s.name)));
  }
  if (!plain) {
    throw ScenarioError(fmt::format(
        "{}: name: the file has no name key and its file name '{}' is not a plain name "
        "(letters, digits, '.', '_' or '-'); add a name key", ctx.origin, echoed(default_name)));
  }

  const TimeSettings& t = s.time;
  const auto check_multiple = [&](const std::string& path, double value) {
    if (exceeds_step_limit(value, t.physics_dt_s)) {
      // The count is never formed as an integer here: it may be far outside any.
      fail(path, fmt::format("expected at most {} physics steps ({} / physics_dt, the limit per "
                             "run; see docs/scenario-format.md#limits), got {} s / {} s = {:.6g} "
                             "steps",
                             kMaxPhysicsSteps, path, value, t.physics_dt_s,
                             value / t.physics_dt_s));
    }
    if (whole_ratio(value, t.physics_dt_s) == 0) {
      fail(path, fmt::format("expected an integer multiple of physics_dt = {} s, got {} s "
                             "({} steps)", t.physics_dt_s, value, value / t.physics_dt_s));
    }
  };
  // The step count is duration / physics_dt: name the key that a --set changed, if one did.
  const bool dt_overridden =
      ctx.overrides.count("physics_dt") != 0 && ctx.overrides.count("duration") == 0;
  if (dt_overridden && exceeds_step_limit(t.duration_s, t.physics_dt_s)) {
    fail("physics_dt",
         fmt::format("expected at most {} physics steps (duration / physics_dt, the limit per "
                     "run; see docs/scenario-format.md#limits), got {} s / {} s = {:.6g} steps",
                     kMaxPhysicsSteps, t.duration_s, t.physics_dt_s,
                     t.duration_s / t.physics_dt_s));
  }
  check_multiple("duration", t.duration_s);
  check_multiple("control_dt", t.control_dt_s);
  check_multiple("output.dt", t.output_dt_s);

  const VehicleParams& v = s.plant.vehicle;
  const Vec3& J = v.inertia_kg_m2;
  if (J.x() + J.y() < J.z() || J.y() + J.z() < J.x() || J.z() + J.x() < J.y()) {
    fail("vehicle.inertia",
         fmt::format("expected principal moments that satisfy the triangle inequality (each <= "
                     "the sum of the other two), got [{}, {}, {}]", J.x(), J.y(), J.z()));
  }
  if (!(v.rotor.thrust_min_N < v.rotor.thrust_max_N)) {
    fail("vehicle.rotor.thrust_max",
         fmt::format("expected thrust_max > thrust_min = {} N, got {} N", v.rotor.thrust_min_N,
                     v.rotor.thrust_max_N));
  }
  if (v.rotor.time_constant_s > 0.0 && v.rotor.time_constant_s < t.physics_dt_s) {
    fail("vehicle.rotor.time_constant",
         fmt::format("expected 0 (no lag) or at least physics_dt = {} s so that RK4 resolves the "
                     "lag, got {} s", t.physics_dt_s, v.rotor.time_constant_s));
  }

  const ForceControlParams& p = s.force_control;
  if (!(p.correction_min_m < p.correction_max_m)) {
    fail("force_control.correction_limits.max",
         fmt::format("expected max > min = {} m, got {} m", p.correction_min_m,
                     p.correction_max_m));
  }
  if (p.mode == ForceControlMode::kImpedanceReference) {
    if (!(p.filter.k > 0.0)) {
      fail("force_control.filter.k",
           "expected k > 0 with mode impedance_reference (eq. 8 divides by k_eff)");
    }
    if (!(p.assumed_stiffness_N_per_m > 0.0)) {
      fail("force_control.assumed_ceiling.stiffness",
           "expected a stiffness > 0 with mode impedance_reference (eq. 8)");
    }
  }

  const InitialState& i = s.initial;
  const Envelope& env = s.envelope;
  const auto within = [&](const char* key, double value, double limit, const char* limit_key,
                          const char* unit) {
    if (value > limit) {
      fail(std::string("initial.") + key,
           fmt::format("expected a norm within envelope.{} = {} {}, got {} {}", limit_key, limit,
                       unit, value, unit));
    }
  };
  within("position", i.position_W_m.norm(), env.max_distance_m, "max_distance", "m");
  within("velocity", i.velocity_W_m_s.norm(), env.max_speed_m_s, "max_speed", "m/s");
  within("body_rates", i.body_rates_B_rad_s.norm(), env.max_body_rate_rad_s, "max_body_rate",
         "rad/s");
  const double tilt = tilt_angle(quaternion_from_euler(i.attitude).toRotationMatrix());
  if (tilt > env.max_tilt_rad) {
    fail("initial.attitude", fmt::format("expected a tilt within envelope.max_tilt = {} rad, got "
                                         "{} rad", env.max_tilt_rad, tilt));
  }

  // What running it would check besides (the controller's own checks, its registry's kind):
  // the core's one verdict (kinds/scenario_check.hpp), reported at the key's line or --set.
  if (const std::optional<ScenarioIssue> issue = check_scenario(s)) fail(issue->key, issue->message);
}

/// The list NAME of `node` (created empty if absent) for --set `text` to address its item I: it
/// must be a list with at least I items (item I is then set, or appended when I is its size).
YAML::Node list_for_item(YAML::Node& node, const std::pair<std::string_view, std::size_t>& item,
                         const std::string& text) {
  const std::string name(item.first);
  YAML::Node list = node[name];
  if (list.IsDefined() && !list.IsNull() && !list.IsSequence()) {
    throw ScenarioError(
        fmt::format("--set {}: '{}' is not a list", echoed_option(text), echoed(name)));
  }
  const std::size_t size = list.IsSequence() ? list.size() : 0;
  if (item.second > size) {
    throw ScenarioError(fmt::format("--set {}: '{}' has {} items; an item may be set up to index "
                                    "{} (the next one)",
                                    echoed_option(text), echoed(name), size, size));
  }
  if (size == 0) node[name] = YAML::Node(YAML::NodeType::Sequence);
  return node[name];
}

/// Splits "a.b.c=value" and applies it to the tree.
void apply_override(YAML::Node& root, const std::string& text, Context& ctx) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ScenarioError(fmt::format("--set {}: expected key.path=value", echoed_option(text)));
  }
  const std::string path = text.substr(0, eq);
  YAML::Node value;
  try {
    value = parse_yaml_bounded(text.substr(eq + 1), "--set");
  } catch (const YamlInputError& e) {
    constexpr std::string_view kMalformed = "malformed YAML: ";
    const std::string_view detail = e.detail();
    throw ScenarioError(
        detail.starts_with(kMalformed)
            ? fmt::format("--set {}: the value is not valid YAML: {}", echoed_option(text),
                          detail.substr(kMalformed.size()))
            : fmt::format("--set {}: the value is refused: {}", echoed_option(text), detail));
  }
  std::vector<std::string> keys;
  std::stringstream parts(path);
  for (std::string part; std::getline(parts, part, '.');) {
    if (part.empty()) {
      throw ScenarioError(
          fmt::format("--set {}: empty key in '{}'", echoed_option(text), echoed(path)));
    }
    keys.push_back(part);
  }
  if (path.back() == '.') {
    throw ScenarioError(
        fmt::format("--set {}: empty key in '{}'", echoed_option(text), echoed(path)));
  }
  YAML::Node node;
  node.reset(root);
  std::string walked;
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    walked = join(walked, keys[i]);
    // NAME[I]: item I of the list NAME, which must have it (or I items: then it is appended).
    if (const auto item = indexed_key(keys[i])) {
      YAML::Node seq = list_for_item(node, *item, text);
      if (item->second == seq.size()) seq.push_back(YAML::Node(YAML::NodeType::Map));
      YAML::Node next = seq[item->second];
      if (!next.IsMap()) {
        throw ScenarioError(fmt::format("--set {}: '{}' is not a section of keys",
                                        echoed_option(text), echoed(walked)));
      }
      node.reset(next);
      continue;
    }
    YAML::Node child = node[keys[i]];
    if (!child.IsDefined() || child.IsNull()) {
      node[keys[i]] = YAML::Node(YAML::NodeType::Map);
    } else if (!child.IsMap()) {
      throw ScenarioError(fmt::format("--set {}: '{}' is not a section of keys",
                                      echoed_option(text), echoed(walked)));
    }
    YAML::Node next = node[keys[i]];
    node.reset(next);
  }
  // KEY[I]=VALUE: item I replaced (or, I being the list's size, appended).
  if (const auto item = indexed_key(keys.back())) {
    YAML::Node seq = list_for_item(node, *item, text);
    if (item->second == seq.size()) {
      seq.push_back(value);
    } else {
      seq[item->second] = value;
    }
    ctx.overrides[path] = text;
    return;
  }
  node[keys.back()] = value;
  ctx.overrides[path] = text;
}

Scenario read(Section& root, const std::string& default_name) {
  Scenario s;  // every absent key keeps the value of Scenario{}: the one place of the defaults
  s.name = default_name;
  read_table(root, scenario_schema(), &s, "", s);
  root.finish();
  check_relations(root.ctx(), root.node(), s, default_name);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Writing

std::string num(double x) { return fmt::format("{}", x); }

/// The comment scenario.yaml gives a value: its unit.
std::string comment_of(const SchemaField& f, const std::string& section_unit) {
  std::string unit = f.unit_in(section_unit);
  if (f.kind == FieldKind::kVec3 && !f.hint.empty()) unit = f.hint + " in " + unit;
  if (f.kind == FieldKind::kLimit) unit += ", null = none";
  return unit;
}

void write_schedule(YAML::Emitter& out, const Schedule& s, const std::string& unit) {
  if (s.changes().empty()) {
    out << num(s.initial_value()) << YAML::Comment(unit);
    return;
  }
  out << YAML::BeginMap;
  out << YAML::Key << "initial" << YAML::Value << num(s.initial_value()) << YAML::Comment(unit);
  out << YAML::Key << "changes" << YAML::Value << YAML::BeginSeq;
  for (const ScheduleChange& c : s.changes()) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "time" << YAML::Value << num(c.time_s);
    out << YAML::Key << "value" << YAML::Value << num(c.value);
    out << YAML::Key << "ramp" << YAML::Value << num(c.ramp_duration_s);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
}

/// Every key of `table` with its value in `object`; comments (units) unless `flow`.
void write_table(YAML::Emitter& out, const SchemaTable& table, void* object,
                 const std::string& section_unit, bool flow) {
  for (const SchemaField& f : table.fields) {
    // A kind without parameters (paper) has no controller.params, a scenario without planes
    // no environment.planes: their text is as before.
    if (f.kind == FieldKind::kKindParams && f.kind_params(object).empty()) continue;
    if (f.kind == FieldKind::kList && f.list_size(object) == 0) continue;
    out << YAML::Key << f.key << YAML::Value;
    const std::string comment = comment_of(f, section_unit);
    switch (f.kind) {
      case FieldKind::kNumber: out << num(f.get_number(object)); break;
      case FieldKind::kLimit: {
        const double x = f.get_number(object);
        if (std::isfinite(x)) {
          out << num(x);
        } else {
          out << YAML::Null;
        }
        break;
      }
      case FieldKind::kVec3: {
        const Vec3 v = f.get_vec3(object);
        out << YAML::Flow << YAML::BeginSeq << num(v.x()) << num(v.y()) << num(v.z())
            << YAML::EndSeq;
        break;
      }
      case FieldKind::kText: out << f.text(object); break;
      case FieldKind::kChoice: out << f.get_choice(object); break;
      case FieldKind::kSchedule: write_schedule(out, f.schedule(object), comment); continue;
      case FieldKind::kKindParams: {
        // In the order the kind declares them, each with its unit.
        const ControllerParamValues& values = f.kind_params(object);
        const ControllerParamTable declared =
            controller_registry().params(f.kind_of_params(object));
        out << YAML::BeginMap;
        for (const ControllerParam& p : declared) {
          if (const double* v = values.find(p.name)) {
            out << YAML::Key << p.name << YAML::Value << num(*v);
            if (!flow) out << YAML::Comment(p.unit);
          }
        }
        for (const std::pair<std::string, double>& entry : values.values()) {
          // Values the kind does not declare (a plain reference: lambdas may capture it).
          const std::string& name = entry.first;
          const double value = entry.second;
          const bool known =
              std::any_of(declared.begin(), declared.end(),
                          [&](const ControllerParam& p) { return p.name == name; });
          if (!known) out << YAML::Key << name << YAML::Value << num(value);
        }
        out << YAML::EndMap;
        continue;
      }
      case FieldKind::kSection:
        if (f.flow) out << YAML::Flow;
        out << YAML::BeginMap;
        write_table(out, *f.table, f.child(object), f.section_unit, f.flow);
        out << YAML::EndMap;
        continue;
      case FieldKind::kList:
        out << YAML::BeginSeq;
        for (std::size_t i = 0; i < f.list_size(object); ++i) {
          out << YAML::BeginMap;
          write_table(out, *f.table, f.list_item(object, i), f.section_unit, flow);
          out << YAML::EndMap;
        }
        out << YAML::EndSeq;
        continue;
    }
    if (!flow && !comment.empty()) out << YAML::Comment(comment);
  }
}

}  // namespace

std::optional<double> yaml_number(const std::string& text) {
  // Plain decimals take std::from_chars, which rounds correctly as the stringstream does: the
  // same value, without the stream that was the largest part of reading a parsed scenario.
  const char* p = text.data();
  const char* const end = p + text.size();
  const auto digits = [&] {
    const char* start = p;
    while (p != end && *p >= '0' && *p <= '9') ++p;
    return p != start;
  };
  if (p != end && *p == '-') ++p;
  bool plain = digits();
  if (plain && p != end && *p == '.') {
    ++p;
    digits();
  }
  if (plain && p != end && (*p == 'e' || *p == 'E')) {
    ++p;
    if (p != end && (*p == '+' || *p == '-')) ++p;
    plain = digits();
  }
  double value = 0.0;
  if (plain && p == end) {
    const auto [last, error] = std::from_chars(text.data(), end, value);
    if (error == std::errc() && last == end) return value;
  }
  if (YAML::convert<double>::decode(YAML::Node(text), value)) return value;
  return std::nullopt;
}

ScenarioSource read_scenario_file(const std::string& path) {
  try {
    return ScenarioSource{path, read_text_file(path, kMaxYamlFileBytes, "scenario file"),
                          std::filesystem::path(path).stem().string()};
  } catch (const FileReadError& e) {
    throw ScenarioError(e.what());
  }
}

namespace {

/// The text's tree, checked to be a mapping (ScenarioError otherwise).
YAML::Node parse_root(const ScenarioSource& source) {
  YAML::Node root;
  try {
    root = parse_yaml_bounded(source.text, source.origin);
  } catch (const YamlInputError& e) {
    throw ScenarioError(e.what());
  }
  if (!root.IsDefined() || root.IsNull()) {
    throw ScenarioError(fmt::format("{}: empty; expected a mapping of scenario keys", source.origin));
  }
  if (!root.IsMap()) {
    throw ScenarioError(fmt::format("{}:{}: expected a mapping of scenario keys at the top level, "
                                    "got {}", source.origin, root.Mark().line + 1,
                                    describe_node(root)));
  }
  return root;
}

/// Applies `overrides` to `root`, then reads and validates the scenario.
Scenario read_with(YAML::Node& root, const std::vector<std::string>& overrides, Context& ctx,
                   const ScenarioSource& source) {
  for (const std::string& o : overrides) apply_override(root, o, ctx);
  Section top(ctx, root, "", &scenario_schema());
  try {
    return read(top, source.default_name);
  } catch (const YAML::Exception& e) {
    // Only reached on an unforeseen shape of input; still name the source.
    throw ScenarioError(fmt::format("{}: {}", source.origin, e.what()));
  }
}

}  // namespace

Scenario load_scenario(const ScenarioSource& source, const std::vector<std::string>& overrides) {
  Context ctx;
  ctx.origin = source.origin;
  YAML::Node root = parse_root(source);
  return read_with(root, overrides, ctx, source);
}

std::string scenario_key_location(const ScenarioSource& source,
                                  const std::vector<std::string>& overrides,
                                  const std::string& key) {
  Context ctx;
  ctx.origin = source.origin;
  YAML::Node root = parse_root(source);
  for (const std::string& o : overrides) apply_override(root, o, ctx);
  return ctx.where(key, node_at(root, key));
}

struct ScenarioVariants::Parsed {
  YAML::Node root;  ///< the text's tree with the base overrides applied; only copied
  std::map<std::string, std::string> overrides;  ///< Context::overrides after them
  // yaml-cpp promises nothing about concurrent reads of one tree (its const accessors update
  // caches), so copies are taken one at a time. A copy is a small part of a run's set-up.
  mutable std::mutex copying;
};

ScenarioVariants::ScenarioVariants(ScenarioSource source, std::vector<std::string> overrides)
    : source_(std::move(source)), overrides_(std::move(overrides)), parsed_(new Parsed) {
  Context ctx;
  ctx.origin = source_.origin;
  parsed_->root = parse_root(source_);
  for (const std::string& o : overrides_) apply_override(parsed_->root, o, ctx);
  parsed_->overrides = std::move(ctx.overrides);
}

ScenarioVariants::~ScenarioVariants() = default;
ScenarioVariants::ScenarioVariants(ScenarioVariants&&) noexcept = default;
ScenarioVariants& ScenarioVariants::operator=(ScenarioVariants&&) noexcept = default;

Scenario ScenarioVariants::load(const std::vector<std::string>& more_overrides) const {
  YAML::Node root;
  {
    const std::lock_guard<std::mutex> lock(parsed_->copying);
    root = YAML::Clone(parsed_->root);
  }
  Context ctx;
  ctx.origin = source_.origin;
  ctx.overrides = parsed_->overrides;
  try {
    return read_with(root, more_overrides, ctx, source_);
  } catch (const ScenarioError&) {
    // The copy's nodes have no line numbers: load from the text, whose message has them.
  }
  std::vector<std::string> all = overrides_;
  all.insert(all.end(), more_overrides.begin(), more_overrides.end());
  return load_scenario(source_, all);
}

std::string scenario_to_yaml(const Scenario& s) {
  Scenario copy = s;  // the schema's accessors take a mutable object; nothing is changed
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::Comment("quadforce scenario: every key resolved; SI units; see docs/scenario-format.md");
  out << YAML::BeginMap;
  write_table(out, scenario_schema(), &copy, "", false);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace quadforce::io
