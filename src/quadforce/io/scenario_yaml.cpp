#include "quadforce/io/scenario_yaml.hpp"

#include "quadforce/io/files.hpp"
#include "quadforce/io/input_limits.hpp"
#include "quadforce/io/yaml_bounded.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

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

/// Accepted interval of a number, with its description for messages.
struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  std::string describe() const {
    const bool has_lo = std::isfinite(lo);
    const bool has_hi = std::isfinite(hi);
    if (has_lo && has_hi) {
      return fmt::format("a number in {}{}, {}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
    }
    if (has_lo) return fmt::format("a number {} {}", lo_open ? ">" : ">=", lo);
    if (has_hi) return fmt::format("a number {} {}", hi_open ? "<" : "<=", hi);
    return "a finite number";
  }
};

const Range kAny{};
const Range kPositive{0.0, kInf, true, false};
const Range kNonNegative{0.0, kInf, false, false};

template <typename Enum>
using NameTable = std::vector<std::pair<std::string, Enum>>;

const NameTable<DerivativeSource> kDerivativeNames{{"error", DerivativeSource::kError},
                                                   {"measurement", DerivativeSource::kMeasurement}};
const NameTable<ForceControlMode> kModeNames{
    {"none", ForceControlMode::kNone},
    {"force", ForceControlMode::kForce},
    {"force_error", ForceControlMode::kForceError},
    {"impedance_reference", ForceControlMode::kImpedanceReference}};
const NameTable<FilterDiscretisation> kDiscretisationNames{
    {"exact_zoh", FilterDiscretisation::kExactZoh},
    {"forward_euler", FilterDiscretisation::kForwardEuler}};
const NameTable<CorrectionSign> kCorrectionSignNames{
    {"raise_on_deficit", CorrectionSign::kRaiseOnDeficit},
    {"literal_epsilon", CorrectionSign::kLiteralEpsilon}};
const NameTable<EngageMode> kEngageNames{{"on_contact", EngageMode::kOnContact},
                                         {"at_time", EngageMode::kAtTime},
                                         {"always", EngageMode::kAlways}};

/// A mapping of keys being read; remembers which keys were read so that finish() can reject
/// every other one.
class Section {
 public:
  Section(const Context& ctx, YAML::Node node, std::string path)
      : ctx_(&ctx), node_(std::move(node)), path_(std::move(path)) {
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

  bool has(const std::string& key) {
    return node_.IsDefined() && node_[key].IsDefined();
  }

  /// The node under key (undefined if absent); marks the key as known.
  YAML::Node get(const std::string& key) {
    known_.insert(key);
    if (!node_.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    YAML::Node n = node_[key];
    return n;
  }

  YAML::Node required(const std::string& key, const std::string& expected) {
    YAML::Node n = get(key);
    if (!n.IsDefined()) ctx_->fail(path_of(key), node_, "missing; expected " + expected);
    return n;
  }

  Section section(const std::string& key) { return Section(*ctx_, get(key), path_of(key)); }

  double number(const std::string& key, std::optional<double> fallback, const Range& range,
                const std::string& unit) {
    YAML::Node n = get(key);
    if (!n.IsDefined()) {
      if (!fallback) ctx_->fail(path_of(key), node_, "missing; expected " + expected(range, unit));
      return *fallback;
    }
    return to_number(n, path_of(key), range, unit);
  }

  /// A bound that may be null (no bound: returns `none`).
  double limit(const std::string& key, double none, const Range& range, const std::string& unit) {
    YAML::Node n = get(key);
    if (!n.IsDefined() || n.IsNull()) return none;
    return to_number(n, path_of(key), range, unit + ", or null for none");
  }

  Vec3 vec3(const std::string& key, const Vec3& fallback, const Range& range,
            const std::string& unit) {
    YAML::Node n = get(key);
    if (!n.IsDefined()) return fallback;
    const std::string what = "a list of 3 numbers (" + unit + ")";
    if (!n.IsSequence() || n.size() != 3) {
      ctx_->fail(path_of(key), n, "expected " + what + ", got " + describe_node(n) +
                                      (n.IsSequence() ? fmt::format(" of {}", n.size()) : ""));
    }
    Vec3 v;
    for (std::size_t i = 0; i < 3; ++i) {
      v[static_cast<Eigen::Index>(i)] =
          to_number(n[i], fmt::format("{}[{}]", path_of(key), i), range, unit);
    }
    return v;
  }

  std::string text(const std::string& key, const std::string& fallback) {
    YAML::Node n = get(key);
    if (!n.IsDefined()) return fallback;
    if (!n.IsScalar()) ctx_->fail(path_of(key), n, "expected a string, got " + describe_node(n));
    return n.Scalar();
  }

  template <typename Enum>
  Enum choice(const std::string& key, const NameTable<Enum>& options, std::optional<Enum> fallback) {
    YAML::Node n = get(key);
    std::string names;
    for (const auto& [name, value] : options) names += (names.empty() ? "" : ", ") + name;
    if (!n.IsDefined()) {
      if (!fallback) ctx_->fail(path_of(key), node_, "missing; expected one of " + names);
      return *fallback;
    }
    if (n.IsScalar()) {
      for (const auto& [name, value] : options) {
        if (n.Scalar() == name) return value;
      }
    }
    ctx_->fail(path_of(key), n, "expected one of " + names + ", got " + describe_node(n));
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

  /// Rejects keys that were never read, and duplicates.
  void finish() const {
    if (!node_.IsDefined()) return;
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      const std::string key = kv.first.Scalar();
      const std::string shown = path_of(echoed(key));  // a key may be any length
      if (!seen.insert(key).second) ctx_->fail(shown, kv.first, "duplicate key");
      if (known_.count(key) == 0) {
        std::string names;
        for (const std::string& k : known_) names += (names.empty() ? "" : ", ") + k;
        ctx_->fail(shown, kv.first,
                   fmt::format("unknown key '{}'; the keys here are: {}", echoed(key), names));
      }
    }
  }

 private:
  static std::string expected(const Range& range, const std::string& unit) {
    return unit.empty() ? range.describe() : range.describe() + " (" + unit + ")";
  }

  const Context* ctx_;
  YAML::Node node_;
  std::string path_;
  std::set<std::string> known_;
};

PidGains read_pid(Section s, const PidGains& fallback, const std::string& unit) {
  PidGains g;
  g.kp = s.number("kp", fallback.kp, kNonNegative, unit + " per unit error");
  g.ki = s.number("ki", fallback.ki, kNonNegative, unit + " per unit error times s");
  g.kd = s.number("kd", fallback.kd, kNonNegative, unit + " per unit error rate");
  g.integral_limit = s.limit("integral_limit", kInf, kPositive, unit);
  s.finish();
  return g;
}

Schedule read_schedule(Section& parent, const std::string& key, std::optional<double> fallback,
                       const std::string& unit) {
  YAML::Node n = parent.get(key);
  const Context& ctx = parent.ctx();
  const std::string path = parent.path_of(key);
  if (!n.IsDefined()) {
    if (!fallback) {
      ctx.fail(path, parent.node(), "missing; expected a number (" + unit +
                                        ") or a mapping with initial and changes");
    }
    return Schedule(*fallback);
  }
  if (n.IsScalar()) return Schedule(parent.to_number(n, path, kAny, unit));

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
  return Schedule(initial, std::move(changes));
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
  node[keys.back()] = value;
  ctx.overrides[path] = text;
}

Scenario read(Section& root, const std::string& default_name) {
  Scenario s;
  const Context& ctx = root.ctx();
  s.name = root.text("name", default_name);
  // The name becomes the default output directory runs/NAME: keep it a plain file name.
  const bool plain = !s.name.empty() && s.name != "." && s.name != ".." &&
                     s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789._-") == std::string::npos;
  if (!plain && root.has("name")) {
    ctx.fail("name", root.get("name"),
             fmt::format("expected a name of letters, digits, '.', '_' or '-', got '{}'",
                         echoed(s.name)));
  }
  if (!plain) {
    throw ScenarioError(fmt::format(
        "{}: name: the file has no name key and its file name '{}' is not a plain name "
        "(letters, digits, '.', '_' or '-'); add a name key", ctx.origin, echoed(s.name)));
  }
  s.description = root.text("description", "");

  TimeSettings& t = s.time;
  t.duration_s = root.number("duration", std::nullopt, kPositive, "s");
  t.physics_dt_s = root.number("physics_dt", std::nullopt,
                               Range{kMinPhysicsDt_s, kMaxPhysicsDt_s, false, false},
                               "s; see the limits in docs/scenario-format.md");
  t.control_dt_s = root.number("control_dt", std::nullopt, kPositive, "s");
  s.plant.gravity_m_s2 = root.number("gravity", 9.81, kNonNegative, "m/s^2");

  Section output = root.section("output");
  t.output_dt_s = output.number("dt", t.control_dt_s, kPositive, "s");
  output.finish();
  const auto check_multiple = [&](const std::string& path, double value, const YAML::Node& n) {
    if (exceeds_step_limit(value, t.physics_dt_s)) {
      // The count is never formed as an integer here: it may be far outside any.
      ctx.fail(path, n,
               fmt::format("expected at most {} physics steps ({} / physics_dt, the limit per "
                           "run; see docs/scenario-format.md#limits), got {} s / {} s = {:.6g} "
                           "steps",
                           kMaxPhysicsSteps, path, value, t.physics_dt_s,
                           value / t.physics_dt_s));
    }
    if (whole_ratio(value, t.physics_dt_s) == 0) {
      ctx.fail(path, n, fmt::format("expected an integer multiple of physics_dt = {} s, got {} s "
                                    "({} steps)", t.physics_dt_s, value, value / t.physics_dt_s));
    }
  };
  // The step count is duration / physics_dt: name the key that a --set changed, if one did.
  const bool dt_overridden =
      ctx.overrides.count("physics_dt") != 0 && ctx.overrides.count("duration") == 0;
  if (dt_overridden && exceeds_step_limit(t.duration_s, t.physics_dt_s)) {
    ctx.fail("physics_dt", root.get("physics_dt"),
             fmt::format("expected at most {} physics steps (duration / physics_dt, the limit per "
                         "run; see docs/scenario-format.md#limits), got {} s / {} s = {:.6g} steps",
                         kMaxPhysicsSteps, t.duration_s, t.physics_dt_s,
                         t.duration_s / t.physics_dt_s));
  }
  check_multiple("duration", t.duration_s, root.get("duration"));
  check_multiple("control_dt", t.control_dt_s, root.get("control_dt"));
  check_multiple("output.dt", t.output_dt_s, output.has("dt") ? output.get("dt") : root.node());

  {
    Section v = root.section("vehicle");
    VehicleParams& p = s.plant.vehicle;
    const VehicleParams d;
    p.mass_kg = v.number("mass", d.mass_kg, Range{0.0, 1000.0, true, true},
                         "kg; a heavier value suggests grams");
    p.arm_length_m = v.number("arm_length", d.arm_length_m, Range{0.0, 10.0, true, false}, "m");
    p.inertia_kg_m2 = v.vec3("inertia", d.inertia_kg_m2, kPositive, "Ixx, Iyy, Izz in kg m^2");
    const Vec3& J = p.inertia_kg_m2;
    if (J.x() + J.y() < J.z() || J.y() + J.z() < J.x() || J.z() + J.x() < J.y()) {
      ctx.fail(v.path_of("inertia"), v.get("inertia"),
               fmt::format("expected principal moments that satisfy the triangle inequality "
                           "(each <= the sum of the other two), got [{}, {}, {}]",
                           J.x(), J.y(), J.z()));
    }
    p.yaw_moment_coefficient_m =
        v.number("yaw_moment_coefficient", d.yaw_moment_coefficient_m, kPositive, "m (N m per N)");
    p.tool_offset_B_m = v.vec3("tool_offset", d.tool_offset_B_m, kAny, "body x, y, z in m");
    Section r = v.section("rotor");
    p.rotor.thrust_min_N = r.limit("thrust_min", -kInf, kAny, "N");
    p.rotor.thrust_max_N = r.limit("thrust_max", kInf, kAny, "N");
    if (!(p.rotor.thrust_min_N < p.rotor.thrust_max_N)) {
      ctx.fail(r.path_of("thrust_max"), r.get("thrust_max"),
               fmt::format("expected thrust_max > thrust_min = {} N, got {} N",
                           p.rotor.thrust_min_N, p.rotor.thrust_max_N));
    }
    p.rotor.time_constant_s = r.number("time_constant", 0.0, kNonNegative, "s, 0 for no lag");
    if (p.rotor.time_constant_s > 0.0 && p.rotor.time_constant_s < t.physics_dt_s) {
      ctx.fail(r.path_of("time_constant"), r.get("time_constant"),
               fmt::format("expected 0 (no lag) or at least physics_dt = {} s so that RK4 "
                           "resolves the lag, got {} s", t.physics_dt_s, p.rotor.time_constant_s));
    }
    r.finish();
    v.finish();
  }

  {
    Section env = root.section("environment");
    Section c = env.section("ceiling");
    CeilingParams& p = s.plant.ceiling;
    const CeilingParams d;
    p.height_m = c.number("height", d.height_m, kAny, "m");
    p.stiffness_N_per_m = c.number("stiffness", d.stiffness_N_per_m, kNonNegative, "N/m");
    p.damping_N_s_per_m = c.number("damping", d.damping_N_s_per_m, kNonNegative, "N s/m");
    p.yaw_friction_coefficient_m =
        c.number("yaw_friction_coefficient", d.yaw_friction_coefficient_m, kNonNegative,
                 "m (N m of friction torque per N of normal force)");
    p.yaw_friction_rate_scale_rad_s = c.number(
        "yaw_friction_rate_scale", d.yaw_friction_rate_scale_rad_s, kPositive, "rad/s");
    c.finish();
    env.finish();
  }

  {
    Section c = root.section("controller");
    FlightControllerGains& g = s.gains;
    g.derivative = c.choice("derivative", kDerivativeNames, std::optional(DerivativeSource::kError));
    // Defaults: the paper's Table 2.
    g.altitude = read_pid(c.section("altitude"), PidGains{30.0, 0.1, 30.0}, "m/s^2");
    g.roll = read_pid(c.section("roll"), PidGains{10.0, 0.0, 4.0}, "N m");
    g.pitch = read_pid(c.section("pitch"), PidGains{10.0, 0.0, 4.0}, "N m");
    g.yaw = read_pid(c.section("yaw"), PidGains{20.0, 0.0, 4.0}, "N m");
    c.finish();
  }

  {
    Section f = root.section("force_control");
    ForceControlParams& p = s.force_control;
    p.mode = f.choice("mode", kModeNames, std::optional(ForceControlMode::kNone));
    Section q = f.section("filter");
    p.filter.a = q.number("a", 1.0, kPositive, "N s^2/m");
    p.filter.b = q.number("b", 400.0, kNonNegative, "N s/m");
    p.filter.k = q.number("k", 1.0, kNonNegative, "N/m");
    p.filter.discretisation =
        q.choice("discretisation", kDiscretisationNames, std::optional(FilterDiscretisation::kExactZoh));
    p.correction_sign =
        f.choice("correction_sign", kCorrectionSignNames, std::optional(CorrectionSign::kRaiseOnDeficit));
    Section e = f.section("engage");
    p.engage = e.choice("mode", kEngageNames, std::optional(EngageMode::kOnContact));
    p.engage_threshold_N = e.number("threshold", 0.0, kNonNegative, "N");
    p.engage_time_s = e.number("time", 0.0, kNonNegative, "s");
    e.finish();
    Section lim = f.section("correction_limits");
    p.correction_min_m = lim.limit("min", -kInf, kAny, "m");
    p.correction_max_m = lim.limit("max", kInf, kAny, "m");
    if (!(p.correction_min_m < p.correction_max_m)) {
      ctx.fail(lim.path_of("max"), lim.get("max"),
               fmt::format("expected max > min = {} m, got {} m", p.correction_min_m,
                           p.correction_max_m));
    }
    lim.finish();
    Section a = f.section("assumed_ceiling");
    p.assumed_ceiling_height_m = a.number("height", s.plant.ceiling.height_m, kAny, "m");
    p.assumed_stiffness_N_per_m =
        a.number("stiffness", s.plant.ceiling.stiffness_N_per_m, kNonNegative, "N/m");
    if (p.mode == ForceControlMode::kImpedanceReference) {
      if (!(p.filter.k > 0.0)) {
        ctx.fail(q.path_of("k"), q.get("k"),
                 "expected k > 0 with mode impedance_reference (eq. 8 divides by k_eff)");
      }
      if (!(p.assumed_stiffness_N_per_m > 0.0)) {
        ctx.fail(a.path_of("stiffness"), a.has("stiffness") ? a.get("stiffness") : a.node(),
                 "expected a stiffness > 0 with mode impedance_reference (eq. 8)");
      }
    }
    a.finish();
    q.finish();
    f.finish();
  }

  {
    Section r = root.section("references");
    References& ref = s.references;
    ref.z_m = read_schedule(r, "z", std::nullopt, "m");
    ref.roll_rad = read_schedule(r, "roll", 0.0, "rad");
    ref.pitch_rad = read_schedule(r, "pitch", 0.0, "rad");
    ref.yaw_rad = read_schedule(r, "yaw", 0.0, "rad");
    ref.force_N = read_schedule(r, "force", 0.0, "N");
    r.finish();
  }

  {
    Section e = root.section("envelope");
    Envelope& p = s.envelope;
    const Envelope d;
    p.max_distance_m = e.number("max_distance", d.max_distance_m, kPositive, "m");
    p.max_speed_m_s = e.number("max_speed", d.max_speed_m_s, kPositive, "m/s");
    p.max_body_rate_rad_s = e.number("max_body_rate", d.max_body_rate_rad_s, kPositive, "rad/s");
    p.max_tilt_rad = e.number("max_tilt", d.max_tilt_rad, Range{0.0, kPi / 2.0, true, true},
                              "rad");
    e.finish();
  }

  {
    Section i = root.section("initial");
    InitialState& p = s.initial;
    p.position_W_m = i.vec3("position", Vec3::Zero(), kAny, "world x, y, z in m");
    p.velocity_W_m_s = i.vec3("velocity", Vec3::Zero(), kAny, "world x, y, z in m/s");
    const Vec3 rpy = i.vec3("attitude", Vec3::Zero(), kAny, "roll, pitch, yaw in rad");
    p.attitude = EulerZYX{rpy.x(), rpy.y(), rpy.z()};
    p.body_rates_B_rad_s = i.vec3("body_rates", Vec3::Zero(), kAny, "body p, q, r in rad/s");
    const Envelope& env = s.envelope;
    const auto within = [&](const char* key, double value, double limit, const char* limit_key,
                            const char* unit) {
      if (value > limit) {
        ctx.fail(i.path_of(key), i.get(key),
                 fmt::format("expected a norm within envelope.{} = {} {}, got {} {}", limit_key,
                             limit, unit, value, unit));
      }
    };
    within("position", p.position_W_m.norm(), env.max_distance_m, "max_distance", "m");
    within("velocity", p.velocity_W_m_s.norm(), env.max_speed_m_s, "max_speed", "m/s");
    within("body_rates", p.body_rates_B_rad_s.norm(), env.max_body_rate_rad_s, "max_body_rate",
           "rad/s");
    const double tilt = tilt_angle(quaternion_from_euler(p.attitude).toRotationMatrix());
    if (tilt > s.envelope.max_tilt_rad) {
      ctx.fail(i.path_of("attitude"), i.get("attitude"),
               fmt::format("expected a tilt within envelope.max_tilt = {} rad, got {} rad",
                           s.envelope.max_tilt_rad, tilt));
    }
    i.finish();
  }
  root.finish();
  return s;
}

// ---------------------------------------------------------------------------------------------
// Writing

std::string num(double x) { return fmt::format("{}", x); }

class Writer {
 public:
  Writer() { out_.SetIndent(2); }

  void key(const std::string& k) { out_ << YAML::Key << k << YAML::Value; }
  void number(const std::string& k, double x, const std::string& unit) {
    key(k);
    out_ << num(x);
    if (!unit.empty()) out_ << YAML::Comment(unit);
  }
  void limit(const std::string& k, double x, const std::string& unit) {
    key(k);
    if (std::isfinite(x)) {
      out_ << num(x);
    } else {
      out_ << YAML::Null;
    }
    out_ << YAML::Comment(unit + ", null = none");
  }
  void vec3(const std::string& k, const Vec3& v, const std::string& unit) {
    key(k);
    out_ << YAML::Flow << YAML::BeginSeq << num(v.x()) << num(v.y()) << num(v.z())
         << YAML::EndSeq << YAML::Comment(unit);
  }
  void text(const std::string& k, const std::string& v) {
    key(k);
    out_ << v;
  }
  void begin(const std::string& k) {
    key(k);
    out_ << YAML::BeginMap;
  }
  void end() { out_ << YAML::EndMap; }
  void pid(const std::string& k, const PidGains& g) {
    key(k);
    out_ << YAML::Flow << YAML::BeginMap;
    out_ << YAML::Key << "kp" << YAML::Value << num(g.kp);
    out_ << YAML::Key << "ki" << YAML::Value << num(g.ki);
    out_ << YAML::Key << "kd" << YAML::Value << num(g.kd);
    out_ << YAML::Key << "integral_limit" << YAML::Value;
    if (std::isfinite(g.integral_limit)) {
      out_ << num(g.integral_limit);
    } else {
      out_ << YAML::Null;
    }
    out_ << YAML::EndMap;
  }
  void schedule(const std::string& k, const Schedule& s, const std::string& unit) {
    key(k);
    if (s.changes().empty()) {
      out_ << num(s.initial_value()) << YAML::Comment(unit);
      return;
    }
    out_ << YAML::BeginMap;
    out_ << YAML::Key << "initial" << YAML::Value << num(s.initial_value()) << YAML::Comment(unit);
    out_ << YAML::Key << "changes" << YAML::Value << YAML::BeginSeq;
    for (const ScheduleChange& c : s.changes()) {
      out_ << YAML::Flow << YAML::BeginMap;
      out_ << YAML::Key << "time" << YAML::Value << num(c.time_s);
      out_ << YAML::Key << "value" << YAML::Value << num(c.value);
      out_ << YAML::Key << "ramp" << YAML::Value << num(c.ramp_duration_s);
      out_ << YAML::EndMap;
    }
    out_ << YAML::EndSeq << YAML::EndMap;
  }
  YAML::Emitter& emitter() { return out_; }

 private:
  YAML::Emitter out_;
};

template <typename Enum>
std::string name_of(Enum value, const NameTable<Enum>& options) {
  for (const auto& [name, v] : options) {
    if (v == value) return name;
  }
  return "?";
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
  Section top(ctx, root, "");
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
  Writer w;
  YAML::Emitter& out = w.emitter();
  out << YAML::Comment("quadforce scenario: every key resolved; SI units; see docs/scenario-format.md");
  out << YAML::BeginMap;
  w.text("name", s.name);
  w.text("description", s.description);
  w.number("duration", s.time.duration_s, "s");
  w.number("physics_dt", s.time.physics_dt_s, "s, RK4 step");
  w.number("control_dt", s.time.control_dt_s, "s, a multiple of physics_dt");
  w.number("gravity", s.plant.gravity_m_s2, "m/s^2");
  w.begin("output");
  w.number("dt", s.time.output_dt_s, "s, trajectory sample period");
  w.end();

  const VehicleParams& v = s.plant.vehicle;
  w.begin("vehicle");
  w.number("mass", v.mass_kg, "kg");
  w.number("arm_length", v.arm_length_m, "m");
  w.vec3("inertia", v.inertia_kg_m2, "Ixx, Iyy, Izz in kg m^2");
  w.number("yaw_moment_coefficient", v.yaw_moment_coefficient_m, "m, C of eq. (2)");
  w.vec3("tool_offset", v.tool_offset_B_m, "body x, y, z in m");
  w.begin("rotor");
  w.limit("thrust_min", v.rotor.thrust_min_N, "N");
  w.limit("thrust_max", v.rotor.thrust_max_N, "N");
  w.number("time_constant", v.rotor.time_constant_s, "s, 0 = no lag");
  w.end();
  w.end();

  const CeilingParams& c = s.plant.ceiling;
  w.begin("environment");
  w.begin("ceiling");
  w.number("height", c.height_m, "m");
  w.number("stiffness", c.stiffness_N_per_m, "N/m");
  w.number("damping", c.damping_N_s_per_m, "N s/m");
  w.number("yaw_friction_coefficient", c.yaw_friction_coefficient_m, "m");
  w.number("yaw_friction_rate_scale", c.yaw_friction_rate_scale_rad_s, "rad/s");
  w.end();
  w.end();

  w.begin("controller");
  w.text("derivative", name_of(s.gains.derivative, kDerivativeNames));
  w.pid("altitude", s.gains.altitude);
  w.pid("roll", s.gains.roll);
  w.pid("pitch", s.gains.pitch);
  w.pid("yaw", s.gains.yaw);
  w.end();

  const ForceControlParams& f = s.force_control;
  w.begin("force_control");
  w.text("mode", name_of(f.mode, kModeNames));
  w.begin("filter");
  w.number("a", f.filter.a, "N s^2/m");
  w.number("b", f.filter.b, "N s/m");
  w.number("k", f.filter.k, "N/m");
  w.text("discretisation", name_of(f.filter.discretisation, kDiscretisationNames));
  w.end();
  w.text("correction_sign", name_of(f.correction_sign, kCorrectionSignNames));
  w.begin("engage");
  w.text("mode", name_of(f.engage, kEngageNames));
  w.number("threshold", f.engage_threshold_N, "N");
  w.number("time", f.engage_time_s, "s");
  w.end();
  w.begin("correction_limits");
  w.limit("min", f.correction_min_m, "m");
  w.limit("max", f.correction_max_m, "m");
  w.end();
  w.begin("assumed_ceiling");
  w.number("height", f.assumed_ceiling_height_m, "m");
  w.number("stiffness", f.assumed_stiffness_N_per_m, "N/m");
  w.end();
  w.end();

  w.begin("references");
  w.schedule("z", s.references.z_m, "m");
  w.schedule("roll", s.references.roll_rad, "rad");
  w.schedule("pitch", s.references.pitch_rad, "rad");
  w.schedule("yaw", s.references.yaw_rad, "rad");
  w.schedule("force", s.references.force_N, "N");
  w.end();

  w.begin("initial");
  w.vec3("position", s.initial.position_W_m, "world x, y, z in m");
  w.vec3("velocity", s.initial.velocity_W_m_s, "world x, y, z in m/s");
  w.vec3("attitude",
         Vec3(s.initial.attitude.roll_rad, s.initial.attitude.pitch_rad,
              s.initial.attitude.yaw_rad),
         "roll, pitch, yaw in rad");
  w.vec3("body_rates", s.initial.body_rates_B_rad_s, "body p, q, r in rad/s");
  w.end();

  w.begin("envelope");
  w.number("max_distance", s.envelope.max_distance_m, "m");
  w.number("max_speed", s.envelope.max_speed_m_s, "m/s");
  w.number("max_body_rate", s.envelope.max_body_rate_rad_s, "rad/s");
  w.number("max_tilt", s.envelope.max_tilt_rad, "rad");
  w.end();
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace quadforce::io
